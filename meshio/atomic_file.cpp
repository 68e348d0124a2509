// atomic_file.cpp: see atomic_file.h.
#include "meshio/atomic_file.h"

#include "meshio/image_io.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <thread>
#include <unistd.h>

namespace mltedit {

namespace fs = std::filesystem;

namespace {

// The live temporary files, readable from a signal handler: fixed slots of fixed size, each
// published by its `used` flag after its name is written (only async-signal-safe calls read it).
constexpr int kSlots = 16;
constexpr size_t kPathMax = 4096;
struct Slot {
    std::atomic<bool> used{false};
    char path[kPathMax];
};
Slot g_slots[kSlots];
std::mutex g_slots_mutex; // between threads registering; the handler takes no lock

extern "C" void remove_temporaries_and_reraise(int sig) {
    for (Slot& s : g_slots)
        if (s.used.load()) ::unlink(s.path);
    const char msg[] = "mltedit: interrupted; no output written\n";
    ssize_t ignored = ::write(2, msg, sizeof msg - 1);
    (void)ignored;
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

void install_handlers_once() {
    static std::once_flag once;
    std::call_once(once, [] {
        for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
            struct sigaction old {};
            ::sigaction(sig, nullptr, &old);
            if (old.sa_handler == SIG_IGN) continue; // nohup and friends: keep ignoring it
            struct sigaction sa {};
            sa.sa_handler = remove_temporaries_and_reraise;
            sigemptyset(&sa.sa_mask);
            ::sigaction(sig, &sa, nullptr);
        }
    });
}

// The slot holding `path`, or -1 when every slot is taken or the name is too long (the file is
// then only removed by the destructor, as before).
int register_temporary(const std::string& path) {
    install_handlers_once();
    if (path.size() >= kPathMax) return -1;
    std::lock_guard<std::mutex> lock(g_slots_mutex);
    for (int i = 0; i < kSlots; ++i) {
        if (g_slots[i].used.load()) continue;
        std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
        g_slots[i].used.store(true);
        return i;
    }
    return -1;
}

void unregister_temporary(int slot) {
    if (slot < 0) return;
    std::lock_guard<std::mutex> lock(g_slots_mutex);
    g_slots[slot].used.store(false);
}

} // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
    fs::path parent = fs::path(path_).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
        throw ImageError("cannot write '" + path_ + "': folder '" + parent.string() +
                         "' does not exist");
    temp_ = path_ + ".tmp-" + std::to_string(static_cast<long>(getpid()));
    slot_ = register_temporary(temp_);
}

AtomicFile::~AtomicFile() {
    unregister_temporary(slot_);
    if (committed_) return;
    std::error_code ec; // a destructor must not throw; a missing file is fine
    fs::remove(temp_, ec);
}

void AtomicFile::commit() {
    std::error_code ec;
    fs::rename(temp_, path_, ec);
    if (ec) throw ImageError("cannot write '" + path_ + "': rename failed: " + ec.message());
    committed_ = true;
    unregister_temporary(slot_); // the name is the user's file now: a late signal must not touch it
    slot_ = -1;
}

void OutputSet::commit_all() {
    if (const char* delay = std::getenv("MLTEDIT_FAULT_COMMIT_DELAY_MS")) {
        std::fprintf(stderr, "fault: pausing before commit\n");
        std::fflush(stderr);
        std::this_thread::sleep_for(std::chrono::milliseconds(std::atoll(delay)));
    }
    for (auto& f : files_)
        f->commit();
}

} // namespace mltedit
