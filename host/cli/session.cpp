// `mltedit session SCENE --edit EDIT [--source H.exr] -o OUT.exr`: an edit session (issue 15).
//
// It loads S, builds the kernels, uploads the scene and checks (or renders) H once, then runs a
// progressive re-render of the edit and watches the edit file with inotify. Each save re-reads
// the edit, re-uploads only the material tables and textures (set_material_tables,
// upload_material_tables: geometry, BVH and lights do not change with an edit) and restarts the
// re-render, cancelling one in flight. OUT.exr and OUT.png are rewritten atomically at each
// refinement, with one line per refinement on stdout: the split reached, the seconds since the
// save and the estimated relative error. An edit that fails to load is reported (file:line:col)
// and the session keeps the last good one. SIGINT, SIGTERM or SIGHUP end it with exit 0 after
// the write in progress: the signals are blocked and read from a signalfd, so no write is ever
// cut short and no temporary file is left.
//
// Every rerender option applies to each re-render; --progressive sets the refinement interval
// (default 1 s; the first comes after 0.25 s and the interval doubles up to it) and --time, if
// given, bounds each re-render. Without --time each re-render stops at --spp.
#include "host/cli/rerender_cli.h"
#include "host/cl/kernel_program.h"
#include "host/util/image.h"
#include "host/util/world.h"
#include "host/render/sampling_control.h"
#include "host/rerender/rerender.h"
#include "meshio/atomic_file.h"
#include "meshio/edit.h"

#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <optional>
#include <poll.h>
#include <sys/inotify.h>
#include <sys/signalfd.h>
#include <unistd.h>

namespace mltedit::cli {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// A file descriptor closed on scope exit.
struct Fd {
    int fd = -1;
    explicit Fd(int f) : fd(f) {}
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
    Fd(const Fd&) = delete;
    Fd& operator=(const Fd&) = delete;
};

// The signals that end a session, blocked in every thread (the mask is inherited by the threads
// the OpenCL runtime starts later) and read from a signalfd.
sigset_t session_signals() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    return set;
}

// What the session waits on: saves of the edit file and the ending signals.
class Watch {
  public:
    explicit Watch(const std::string& edit_path)
        : signals_(::signalfd(-1, &mask_, SFD_NONBLOCK | SFD_CLOEXEC)),
          inotify_(::inotify_init1(IN_NONBLOCK | IN_CLOEXEC)) {
        if (signals_.fd < 0 || inotify_.fd < 0)
            throw std::runtime_error(fmt::format("session: cannot watch {}: {}", edit_path,
                                                 std::strerror(errno)));
        namespace fs = std::filesystem;
        fs::path p = fs::absolute(edit_path);
        name_ = p.filename().string();
        // The folder, not the file: editors save by writing a new file and renaming it over the
        // old one, which a watch on the old file's inode would miss.
        if (::inotify_add_watch(inotify_.fd, p.parent_path().c_str(),
                                IN_CLOSE_WRITE | IN_MOVED_TO | IN_CREATE) < 0)
            throw std::runtime_error(fmt::format("session: cannot watch the folder of {}: {}",
                                                 edit_path, std::strerror(errno)));
    }

    static sigset_t& mask() { return mask_; }

    // Reads what has arrived without waiting: sets edit_saved / ending. True if either is set.
    bool poll_now() {
        drain();
        return edit_saved || ending;
    }

    // Waits until the edit is saved or a signal arrives.
    void wait() {
        while (!poll_now()) {
            pollfd fds[2] = {{signals_.fd, POLLIN, 0}, {inotify_.fd, POLLIN, 0}};
            if (::poll(fds, 2, -1) < 0 && errno != EINTR)
                throw std::runtime_error(fmt::format("session: poll: {}", std::strerror(errno)));
        }
    }

    // After a save: lets the writer finish (editors write, then rename, then touch) so that one
    // save restarts the render once.
    void settle() {
        ::usleep(30 * 1000);
        drain();
    }

    bool edit_saved = false, ending = false;

  private:
    void drain() {
        signalfd_siginfo si;
        while (::read(signals_.fd, &si, sizeof si) == (ssize_t)sizeof si)
            ending = true;
        alignas(inotify_event) char buf[4096];
        ssize_t n;
        while ((n = ::read(inotify_.fd, buf, sizeof buf)) > 0) {
            for (char* p = buf; p < buf + n;) {
                const auto* ev = reinterpret_cast<const inotify_event*>(p);
                if (ev->len > 0 && name_ == ev->name) edit_saved = true;
                p += sizeof(inotify_event) + ev->len;
            }
        }
    }

    static sigset_t mask_;
    Fd signals_, inotify_;
    std::string name_;
};

sigset_t Watch::mask_ = session_signals();

// RMS over pixels of the standard error, relative to the mean luminance: one figure per
// refinement for the user to watch fall.
double relative_error(const RerenderOutput& r) {
    double var = 0, mean = 0;
    const size_t pixels = r.final_rgb.pixels();
    if (pixels == 0 || r.variance.empty()) return NAN;
    for (size_t p = 0; p < pixels; ++p) {
        var += std::max(0.0f, pixel_luminance(r.variance.rgb, p));
        mean += pixel_luminance(r.final_rgb.rgb, p);
    }
    return mean > 0 ? std::sqrt(var / pixels) / (mean / pixels) : NAN;
}

struct Session {
    const RerenderCli& c;
    const RerenderMethodInfo& method;
    double n1, n2;
    const SceneDesc& s; // run_session's: the geometry is not copied
    std::string exr, png;
    Device& device;
    const cl::Program& program;
    const SourceImage& src;
    HostScene host;
    std::optional<DeviceScene> scene;
    Watch& watch;
    int refinement = 0;

    // The outputs of one refinement, EXR and PNG together (OutputSet).
    void write(const Image& image) {
        OutputSet outputs;
        write_exr(exr, image, &outputs);
        write_png_srgb(png, image.layers[0].rgb, image.width, image.height, &outputs);
        outputs.commit_all();
    }

    Image base_image(const EditedScene& e) const {
        Image out;
        out.width = src.width;
        out.height = src.height;
        add_run_metadata(c, n1, n2, e, device, out);
        out.half = c.common.half;
        return out;
    }

    void report(const std::string& split, double seconds, double error, bool final) {
        ++refinement;
        fmt::print("refinement {}: {} spp, {:.2f} s, est. error {:.2f} %{}\n", refinement, split,
                   seconds, 100 * error, final ? " (done)" : "");
        std::fflush(stdout);
    }

    // T's tables on the device: the first edit builds the whole scene, later ones only the
    // materials and textures.
    void upload(const SceneDesc& t) {
        const bool two = method.scenes == MethodScenes::SourceAndTarget;
        if (!scene) {
            host = two ? prepare_scene(s, &t, scene_overrides(c.common))
                       : prepare_scene(t, nullptr, scene_overrides(c.common));
            scene = upload_scene(device, host);
            return;
        }
        if (two)
            set_material_tables(s, &t, host);
        else
            set_material_tables(t, nullptr, host);
        upload_material_tables(device, host, *scene);
    }

    // One progressive re-render of `e`, from `saved` (the save that asked for it). Returns false
    // if a newer save or a signal cancelled it.
    bool render(const EditedScene& e, Clock::time_point saved) {
        Image base = base_image(e);
        if (e.edited.empty() && !c.no_shortcut) {
            Image out = base;
            take_source(c, src, out);
            write(out);
            fmt::print("refinement {}: the edit changes no material: wrote the source image\n",
                       ++refinement);
            std::fflush(stdout);
            return true;
        }
        upload(e.t);
        RerenderOptions ro = rerender_options(c, method, n1, n2);
        ro.quiet = true;
        if (ro.mlt.bootstrap <= 0)
            ro.mlt.bootstrap = quick_bootstrap_count(scene->info.width * scene->info.height);
        SamplingControl control(c.common.time_budget,
                                c.common.progressive > 0 ? c.common.progressive : 1.0, 0.25);
        control.set_cancel([this] { return watch.poll_now(); });
        ro.control = &control;
        ro.on_snapshot = [&](const RerenderOutput& part) {
            Image snap = base;
            take_output(part, snap);
            snap.metadata["mltedit:snapshot"] = std::to_string(control.snapshots_taken());
            write(snap);
            report(reached_split(part), seconds_since(saved), relative_error(part), false);
        };
        try {
            RerenderOutput r = rerender(device, program, *scene, src, ro);
            Image out = base;
            take_output(r, out);
            write(out);
            report(reached_split(r), seconds_since(saved), relative_error(r), true);
            return true;
        } catch (const SamplingCancelled&) {
            return false;
        }
    }
};

int run_session(RerenderCli& c) {
    if (world::distributed())
        throw std::runtime_error("mltedit session runs in one process; start it without mpirun");
    // Before any thread exists: the OpenCL runtime's threads inherit the mask.
    if (::pthread_sigmask(SIG_BLOCK, &Watch::mask(), nullptr) != 0)
        throw std::runtime_error("session: cannot block SIGINT/SIGTERM/SIGHUP");
    Watch watch(c.edit);
    const RerenderMethodInfo& method = *find_rerender_method(c.method);
    const auto [n1, n2] = split_of(c, method);
    SceneDesc s = load_scene_verbose(c.common);
    const std::string exr = output_exr_path(c.common, s);
    HostScene s_host = prepare_scene(s, nullptr, scene_overrides(c.common));
    Device device(c.common.device);
    std::vector<std::string> kernel_files = method.kernel_files;
    if (c.source.empty()) kernel_files.push_back("path_tracer.cl");
    ProgramBuildStats build;
    cl::Program program = build_kernel_program(device, kernel_files, &build);
    SourceImage src = obtain_source_image(device, program, s_host, source_request(c));
    fmt::print(stderr, "session: {} on {}; watching {} (Ctrl-C ends it)\n", s.path,
               device.description(), c.edit);
    Session session{c,   method, n1, n2, s, exr, png_path_for(exr), device, program, src, {},
                    {},  watch};
    std::optional<EditedScene> good; // the last edit that loaded
    bool good_rendered = false;      // its re-render ran to the end
    bool pending = true;             // an edit (the first, or a save) still to render
    Clock::time_point saved = Clock::now();
    while (!watch.ending) {
        if (pending) {
            pending = false;
            try {
                EditedScene e;
                e.s.path = s.path; // for the metadata; S itself stays in `s`
                e.exr = exr;
                e.t = apply_edit(s, c.edit, LoadOptions{c.common.lenient});
                e.edited = edited_material_names(s, e.t);
                for (const std::string& w : e.t.warnings)
                    fmt::print(stderr, "{}\n", w);
                fmt::print(stderr, "edit: {}\n",
                           e.edited.empty() ? "no material changes"
                                            : fmt::format("changes {}", fmt::join(e.edited, ", ")));
                good = std::move(e);
                good_rendered = false;
            } catch (const SceneError& err) {
                fmt::print(stderr, "{}\nsession: keeping the last good edit\n", err.what());
                if (!good) fmt::print(stderr, "session: waiting for an edit that loads\n");
                // The last good edit's render, if a save cancelled it, goes on below.
            }
            if (good && !good_rendered) good_rendered = session.render(*good, saved);
        }
        if (!watch.edit_saved) watch.wait();
        if (watch.ending) break;
        if (watch.edit_saved) {
            saved = Clock::now();
            watch.settle();
            watch.edit_saved = false;
            pending = true;
        }
    }
    fmt::print(stderr, "session: ended; {} holds the last refinement\n", exr);
    return 0;
}

} // namespace

Command add_session_command(CLI::App& app) {
    auto c = std::make_shared<RerenderCli>();
    CLI::App* sub = app.add_subcommand(
        "session", "Re-render T progressively each time the edit file is saved (Ctrl-C ends it)");
    add_common_options(*sub, c->common);
    add_mlt_options(*sub, c->mlt);
    add_rerender_options(*sub, *c);
    return [c] { return run_session(*c); };
}

} // namespace mltedit::cli
