// A main for a libFuzzer target built without libFuzzer (GCC): replays inputs, then mutates
// them deterministically, so that ctest can run a fuzz target (and the sanitizer build can run
// it under ASan + UBSan). A finding aborts, as under libFuzzer.
//
//   fuzz_TARGET [--mutations N] [--seed S] PATH...
//
// PATH: files, or folders whose files are read in name order. Each input is run once as it
// is; then N mutants (default 0), each a copy of input k mod count with a few bytes replaced,
// inserted or dropped by a xorshift generator seeded with S (default 1): the same N inputs in
// the same order on every run. Prints how many inputs ran.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace
{
std::vector<std::uint8_t> read(const std::filesystem::path& p)
{
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

struct XorShift
{
  std::uint64_t s;
  std::uint64_t next()
  {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return s;
  }
};
} // namespace

int main(int argc, char** argv)
{
  long mutations = 0;
  std::uint64_t seed = 1;
  std::vector<std::vector<std::uint8_t>> inputs;
  for (int a = 1; a < argc; ++a)
  {
    const std::string arg = argv[a];
    if (arg == "--mutations" && a + 1 < argc)
    {
      mutations = std::strtol(argv[++a], nullptr, 10);
      continue;
    }
    if (arg == "--seed" && a + 1 < argc)
    {
      seed = std::strtoull(argv[++a], nullptr, 10);
      continue;
    }
    const std::filesystem::path p(arg);
    if (std::filesystem::is_directory(p))
    {
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::directory_iterator(p))
        if (e.is_regular_file())
          files.push_back(e.path());
      std::sort(files.begin(), files.end());
      for (const auto& f : files)
        inputs.push_back(read(f));
    }
    else if (std::filesystem::is_regular_file(p))
      inputs.push_back(read(p));
    else
    {
      std::fprintf(stderr, "replay: %s is neither a file nor a folder\n", arg.c_str());
      return 2;
    }
  }
  if (inputs.empty())
  {
    std::fprintf(stderr, "replay: no input (give files or folders of the corpus)\n");
    return 2;
  }
  for (const auto& in : inputs)
    LLVMFuzzerTestOneInput(in.data(), in.size());
  XorShift random{seed * 0x9e3779b97f4a7c15ull + 1};
  for (long k = 0; k < mutations; ++k)
  {
    std::vector<std::uint8_t> m = inputs[static_cast<std::size_t>(k) % inputs.size()];
    const int edits = 1 + static_cast<int>(random.next() % 4);
    for (int e = 0; e < edits; ++e)
    {
      const std::uint64_t r = random.next();
      const std::size_t at = m.empty() ? 0 : static_cast<std::size_t>(r >> 8) % m.size();
      switch (r % 3)
      {
      case 0:
        if (!m.empty())
          m[at] = static_cast<std::uint8_t>(r >> 40);
        break;
      case 1:
        m.insert(m.begin() + static_cast<std::ptrdiff_t>(at), static_cast<std::uint8_t>(r >> 40));
        break;
      default:
        if (!m.empty())
          m.erase(m.begin() + static_cast<std::ptrdiff_t>(at));
      }
    }
    LLVMFuzzerTestOneInput(m.data(), m.size());
  }
  std::printf("replay: %zu inputs and %ld mutants ran, no finding\n", inputs.size(), mutations);
  return 0;
}
