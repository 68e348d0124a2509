// atomic_file.h: write-to-temporary-then-rename, so a failed write leaves no partial output.
//
// The temporary file "path.tmp-<pid>" sits in the target's own folder (a rename within one file
// system is atomic). Until commit() succeeds the destructor removes it again.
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
    void commit_all() {
        for (auto& f : files_)
            f->commit();
    }

  private:
    std::vector<std::unique_ptr<AtomicFile>> files_;
};

} // namespace mltedit
