// The output files of one command (-o, --stats-json, --hits), checked before any work and written
// together at the end: each is first written to a temporary beside its target, and only when every
// one of them was written are they renamed into place. A failed run therefore leaves no new file
// and changes no old one (docs/reliability.md).
#pragma once

#include <string>
#include <vector>

namespace octrace::cli {

// True when a and b name the same file: the same inode when both exist, else the same
// weakly canonical path.
bool same_file(const std::string& a, const std::string& b);

class OutputFiles {
 public:
  OutputFiles() = default;
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;
  ~OutputFiles();  // removes every temporary that was not committed

  // Registers the output of `option`. OptionError naming the option when the path is empty, its
  // folder is missing, not a folder or not writable, the path is an existing directory or other
  // non-regular file, or it is the same file as an output registered before.
  void add(const std::string& option, const std::string& path);
  // OptionError naming the option when an output is the same file as one of `inputs` (the
  // scene, the meshes and MTL files it names, a rays file).
  void check_not_inputs(const std::vector<std::string>& inputs) const;
  // Writes the bytes of `option`'s output to its temporary; Error naming the file on failure.
  void stage(const std::string& option, const std::string& bytes);
  // Renames every temporary into place; Error when an output was registered but not staged.
  void commit();

 private:
  struct Output {
    std::string option, path, tmp;
    bool staged = false;
  };
  Output& find(const std::string& option);
  std::vector<Output> outputs_;
};

}  // namespace octrace::cli
