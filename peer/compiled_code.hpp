// Generated C code compiled once per model into a shared library and loaded with dlopen, for the peers that
// generate code (CasADi's code generator today). Free of any peer's types.
//
// The compiler runs as a child process with a wall-clock budget (killed when it overruns); its library is cached
// under a directory named by a hash of the key text, and reused only when the key stored next to it is the same
// text byte for byte (the model's full JSON, the generator's version, the compiler and its flags): a changed URDF,
// compiler or flag never reuses stale code. A compilation that overran its budget is cached too, as a refusal, so
// that the next run does not wait for it again (a larger budget is a different key).
#pragma once

#include <functional>
#include <memory>
#include <string>

namespace cmtm::peer {

// How generated code is compiled. The defaults are this build's C compiler with the library's optimization flags
// (CMake's CMAKE_C_COMPILER and CMAKE_C_FLAGS_RELEASE, no -march: the flags our own code is built with), the cache
// under the build tree, a budget of 120 s and a size cap; the environment overrides each (CMTM_CODEGEN_CC,
// CMTM_CODEGEN_FLAGS, CMTM_CODEGEN_CACHE, CMTM_CODEGEN_BUDGET in seconds, CMTM_CODEGEN_MAX_MB). cmtm::Error for a
// budget or cap that is not a positive number.
struct CompileSettings {
  std::string compiler;
  std::string flags;      // space-separated, before "-fPIC -shared"
  std::string cache_dir;
  double budget_s = 120;
  // Generated code larger than this is not compiled (a refusal without waiting for the budget; a deterministic
  // bound, where the budget depends on the machine). gcc 12 at -O3 compiled CasADi's code here at 25-35 s per MB
  // (0.43 MB: 10 s, 1.5 MB: 37 s; 3.8 MB overran 120 s). CMTM_CODEGEN_MAX_MB overrides it.
  double max_code_mb = 3;
};
CompileSettings compileSettings();

// A loaded shared library; closed when the last owner goes.
class SharedLibrary {
 public:
  explicit SharedLibrary(const std::string& path);  // cmtm::Error with dlerror()'s reason
  ~SharedLibrary();
  SharedLibrary(const SharedLibrary&) = delete;
  SharedLibrary& operator=(const SharedLibrary&) = delete;
  // The address of an exported symbol; cmtm::Error naming it and the library when absent.
  void* symbol(const std::string& name) const;

 private:
  void* handle_ = nullptr;
  std::string path_;
};

// The outcome of compileCached: the library, or why there is none; and what it cost when it was built.
struct CompiledCode {
  std::shared_ptr<SharedLibrary> library;  // null: see refusal
  std::string refusal;                     // "compiling ... exceeded the 120 s budget", a compiler error, ...
  double generate_s = 0, compile_s = 0;    // when the cached library was built (not this run's, if cached)
  bool cached = false;                     // loaded from the cache without generating or compiling
  long long code_bytes = 0;                // size of the generated C file
  std::string directory;                   // the cache entry
};

// The library of `key_text`: from the cache, or by calling `generate(path)` to write the C file at `path`, then the
// compiler. The time of `generate` is measured here; it may throw cmtm::Error (the refusal, not cached). A missing
// compiler is a cmtm::Error naming it (a setup problem, not a property of the model).
CompiledCode compileCached(const std::string& key_text, const std::function<void(const std::string&)>& generate,
                           const CompileSettings& settings);

}  // namespace cmtm::peer
