// A main() for the fuzz targets in a normal build (any compiler, no libFuzzer): runs every file
// given, or every file of every directory given (sorted, README.md skipped), through the
// target's LLVMFuzzerTestOneInput once. A crash or an invariant violation aborts, so the ctest
// <target>_replay fails; replaying no file at all fails too (a test that cannot fail).
//   fuzz_<target>_replay PATH... [--optional PATH]...   (--optional: a path that may be absent,
//   e.g. fuzz/regressions/<target>/ before the target's first finding)
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    bool optional = false;
    if (std::string(argv[i]) == "--optional" && i + 1 < argc) {
      optional = true;
      ++i;
    }
    const fs::path arg(argv[i]);
    std::error_code ec;
    if (optional && !fs::exists(arg, ec)) continue;
    if (fs::is_directory(arg, ec)) {
      std::vector<fs::path> here;
      for (const auto& e : fs::directory_iterator(arg, ec))
        if (e.is_regular_file() && e.path().filename() != "README.md") here.push_back(e.path());
      std::sort(here.begin(), here.end());
      files.insert(files.end(), here.begin(), here.end());
    } else if (fs::is_regular_file(arg, ec)) {
      files.push_back(arg);
    } else {
      std::fprintf(stderr, "%s: no such file or directory: %s\n", argv[0], argv[i]);
      return 2;
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "%s: no input files in the given paths (expected corpus files)\n",
                 argv[0]);
    return 2;
  }
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "%s: cannot read %s\n", argv[0], f.c_str());
      return 2;
    }
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    std::fprintf(stderr, "replaying %s (%zu bytes)\n", f.c_str(), bytes.size());
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
  std::printf("%s: %zu inputs replayed, no crash\n", argv[0], files.size());
  return 0;
}
