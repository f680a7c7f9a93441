#include "kernel_source.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <vector>

#include "octrace/error.h"

namespace octrace::opencl_internal {

namespace {

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot read the kernel source file", p.string()));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool is_regular(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec);
}

std::vector<std::string> split_lines(std::string text) {
  text.erase(std::remove(text.begin(), text.end(), '\r'), text.end());
  // A final newline would otherwise produce one empty extra line.
  if (!text.empty() && text.back() == '\n') text.pop_back();
  std::vector<std::string> lines;
  if (text.empty()) return lines;
  std::size_t start = 0;
  for (;;) {
    const std::size_t nl = text.find('\n', start);
    lines.push_back(text.substr(start, nl == std::string::npos ? std::string::npos : nl - start));
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
  return lines;
}

void flatten_file(const std::filesystem::path& file_in, const std::filesystem::path& root,
                  std::set<std::filesystem::path>& seen, std::string& out) {
  const std::filesystem::path file = std::filesystem::weakly_canonical(file_in);
  if (!seen.insert(file).second) return;
  const std::string rel = file.lexically_relative(root).generic_string();
  const std::vector<std::string> lines = split_lines(read_text(file));
  static const std::regex include_re(R"re(^[ \t]*#[ \t]*include[ \t]*"([^"]+)")re");
  out += fmt::format("#line 1 \"{}\"\n", rel);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::smatch m;
    if (!std::regex_search(lines[i], m, include_re)) {
      out += lines[i];
      out += '\n';
      continue;
    }
    const std::string name = m[1];
    std::filesystem::path target = file.parent_path() / name;
    if (!is_regular(target)) target = root / "core" / name;
    if (!is_regular(target)) {
      throw Error(fmt::format("{}:{}: cannot find \"{}\" beside the file or under core/", rel,
                              i + 1, name));
    }
    flatten_file(target, root, seen, out);
    out += fmt::format("#line {} \"{}\"\n", i + 2, rel);
  }
}

}  // namespace

std::string kernel_source_hash(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;  // the FNV 64-bit offset basis
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;  // the FNV 64-bit prime
  }
  return fmt::format("fnv1a64:{:016x}", h);
}

KernelSource flatten_kernel_tree(const std::filesystem::path& root_in, const std::string& entry) {
  std::error_code ec;
  std::filesystem::path root = std::filesystem::weakly_canonical(root_in, ec);
  if (ec) root = root_in;
  const std::filesystem::path entry_path = root / entry;
  std::set<std::filesystem::path> seen;
  std::string text;
  flatten_file(entry_path, root, seen, text);
  std::string hash = kernel_source_hash(text);
  return KernelSource{std::move(text), std::move(hash), entry_path.string()};
}

}  // namespace octrace::opencl_internal
