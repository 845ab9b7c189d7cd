// The one output gate. Writes command output so that a failure never leaves a partial file behind: every file goes
// to a temporary name beside its target and is renamed over it only once all the command's files are complete
// (temporary files are also removed when SIGINT or SIGTERM ends the command). "-" means standard output; devices and
// pipes (/dev/stdout, a FIFO) are written in place, at the end. Every number written must be finite: a JSON document
// is checked field by field, a CSV file cell by cell (text fields go through csvField, which quotes any text that
// would read as a number), and a non-finite value is an error naming the file and the field, with nothing written.
// Two outputs of one command may not name one file, and checkOutputsBeforeWork validates the locations before the
// command starts its work.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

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

  // A text file; a *.csv is checked cell by cell for nan/inf.
  void add(const std::string& path, const std::string& content);
  // A JSON document, checked field by field and written with `indent` spaces.
  void add(const std::string& path, const nlohmann::json& content, int indent = 1);
  void commit();

 private:
  struct Staged {
    std::string path;     // the target
    std::string tmp;      // its temporary name; empty for standard output and devices
    std::string content;  // kept only for standard output and devices
    int cleanup_slot;     // its entry in the signal handler's table (-1: none)
  };
  struct CreatedDirectory {
    std::string path;
    int cleanup_slot;
  };
  void rollback() noexcept;
  std::vector<Staged> staged_;
  std::vector<CreatedDirectory> created_dirs_;  // made by add(), deepest last
  bool committed_ = false;
};

// One file on its own: an OutputBatch of one.
void writeOutput(const std::string& path, const std::string& content);
void writeOutput(const std::string& path, const nlohmann::json& content, int indent = 1);

// What a command will write, checked before it starts its work (a 9 s run should not end in "cannot open"): no two
// outputs name one file; a file output is not an existing directory; a directory output is not an existing
// non-directory; the nearest existing ancestor of each is a writable directory. "-" (standard output) always passes.
struct PlannedOutputs {
  std::vector<std::string> files;
  std::vector<std::string> directories;
};
void checkOutputsBeforeWork(const PlannedOutputs& outputs);
// Creates the directory (and its parents) if missing; throws cmtm::Error naming it otherwise.
void ensureDirectory(const std::string& dir);

}  // namespace cmtm::cli
