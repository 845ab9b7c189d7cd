// Writes command output so that a failure never leaves a partial file behind: every file goes to a temporary name
// beside its target and is renamed over it only once all the command's files are complete. "-" means standard
// output; devices and pipes (/dev/stdout, a FIFO) are written in place, at the end.
#pragma once

#include <string>
#include <vector>

namespace cmtm::cli {

// The files of one command, written together. add() stages a file (writes it under a temporary name, so that a
// full disk is reported at once, naming the file); commit() renames them all into place. A batch destroyed before
// commit() — the command threw half-way — removes what it staged and the directories it created.
class OutputBatch {
 public:
  OutputBatch() = default;
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  ~OutputBatch();

  void add(const std::string& path, const std::string& content);
  void commit();

 private:
  struct Staged {
    std::string path;     // the target
    std::string tmp;      // its temporary name; empty for standard output and devices
    std::string content;  // kept only for standard output and devices
  };
  void rollback() noexcept;
  std::vector<Staged> staged_;
  std::vector<std::string> created_dirs_;  // made by add(), deepest last
  bool committed_ = false;
};

// One file on its own: an OutputBatch of one.
void writeOutput(const std::string& path, const std::string& content);
// Creates the directory (and its parents) if missing; throws cmtm::Error naming it otherwise.
void ensureDirectory(const std::string& dir);

}  // namespace cmtm::cli
