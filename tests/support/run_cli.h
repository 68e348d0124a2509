// run_cli.h: runs the mltedit binary from a test, capturing its exit status and output, in a
// fresh temporary folder per test.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace mltedit::test {

struct CliResult {
    int status = -1;    // exit status
    std::string output; // stdout and stderr together
};

// Runs `env MLTEDIT_BINARY args` through the shell; `env` is a prefix of VAR=value words.
CliResult run_mltedit(const std::string& args, const std::string& env = "");

// Starts `MLTEDIT_BINARY args` in the background with default signal dispositions (a shell's
// background job would ignore SIGINT), stdout and stderr to `log`, `env` (VAR=value strings)
// added to this process's environment. Returns its pid (waitpid is the caller's).
int spawn_mltedit(const std::vector<std::string>& args, const std::string& log,
                  const std::vector<std::string>& env = {});

// The whole of a text file ("" if it cannot be read).
std::string read_text(const std::string& path);

// A new empty folder under the system temporary directory, removed when the object dies.
class TempDir {
  public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    std::string str(const std::string& name) const { return (path_ / name).string(); }

  private:
    std::filesystem::path path_;
};

} // namespace mltedit::test
