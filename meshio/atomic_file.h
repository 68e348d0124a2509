// atomic_file.h: write-to-temporary-then-rename, so a failed write leaves no partial output.
//
// The temporary file "path.tmp-<pid>" sits in the target's own folder (a rename within one file
// system is atomic). Until commit() succeeds the destructor removes it again.
//
// A destructor does not run when the process is killed, so every live temporary file is also
// registered with a handler for SIGINT, SIGTERM and SIGHUP (installed by the first AtomicFile).
// The handler unlinks them, then lets the signal end the process as it would have (exit status
// 128 + signal in a shell), so Ctrl-C during an output write leaves nothing behind (issue 13).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace mltedit {

class AtomicFile {
  public:
    // Throws ImageError naming `path` when its folder does not exist.
    explicit AtomicFile(std::string path);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    const std::string& temp_path() const { return temp_; }
    // Renames the temporary file onto the target. Throws ImageError naming the target.
    void commit();

  private:
    std::string path_, temp_;
    bool committed_ = false;
    int slot_ = -1; // in the signal handler's registry (atomic_file.cpp); -1: not registered
};

// Files that must appear together or not at all (an EXR and its PNG preview): each is written
// to its temporary file, and only when all of them are written are they renamed into place, in
// the order added. Until commit_all, the destructor removes every temporary file.
class OutputSet {
  public:
    AtomicFile& add(const std::string& path) {
        files_.push_back(std::make_unique<AtomicFile>(path));
        return *files_.back();
    }
    // MLTEDIT_FAULT_COMMIT_DELAY_MS=N (for tests) pauses N ms before the renames, with every
    // temporary file written, after printing "fault: pausing before commit" on stderr: a window in
    // which a test sends a signal.
    void commit_all();

  private:
    std::vector<std::unique_ptr<AtomicFile>> files_;
};

} // namespace mltedit
