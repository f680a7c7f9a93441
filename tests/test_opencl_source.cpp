// The OpenCL program's source: the build step's embedded text against the run-time flattening of
// core/kernel, the flattening rules, the source hash, error names, and every kernel header
// compiling alone as OpenCL C.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "octrace/error.h"
#include "opencl_backend.h"
#include "opencl_launch.h"
#include "opencl_test_skip.h"
#include "test_support.h"

namespace octrace {
namespace {

namespace ocl = opencl_internal;

TEST(OpenclErrors, NamesStatusCodes) {
  EXPECT_STREQ(ocl::cl_error_name(-61), "CL_INVALID_BUFFER_SIZE");
  EXPECT_STREQ(ocl::cl_error_name(-11), "CL_BUILD_PROGRAM_FAILURE");
  EXPECT_STREQ(ocl::cl_error_name(-1001), "CL_PLATFORM_NOT_FOUND_KHR");
  EXPECT_STREQ(ocl::cl_error_name(12345), "CL_UNKNOWN_ERROR");
}

TEST(OpenclSource, EmbeddedTextIsTheRunTimeFlatteningOfTheTree) {
  const ocl::KernelSource embedded = ocl::embedded_kernel_source();
  const ocl::KernelSource runtime = ocl::flatten_kernel_source(OCTRACE_SOURCE_DIR);
  // One flattener and one hash: the build step and OCTRACE_KERNEL_SOURCE_DIR give the same bytes
  // under the same key, so either finds the program the other built.
  EXPECT_EQ(runtime.text, embedded.text) << "the build is stale: rebuild octrace_backend_opencl";
  EXPECT_EQ(runtime.hash, embedded.hash);
  EXPECT_EQ(embedded.hash, ocl::kernel_source_hash(embedded.text));
  EXPECT_EQ(embedded.origin, "embedded");
  // Every quoted include is inlined, the entry file comes first, and compat's FP_CONTRACT pragma
  // precedes every shared header.
  EXPECT_EQ(embedded.text.find("#include \""), std::string::npos);
  EXPECT_EQ(embedded.text.rfind("#line 1 \"backends/opencl/kernel/entry.cl\"\n", 0), 0u);
  const std::size_t first_shared = embedded.text.find("#line 1 \"core/kernel/");
  ASSERT_NE(first_shared, std::string::npos);
  EXPECT_LT(embedded.text.find("#pragma OPENCL FP_CONTRACT OFF"), first_shared);
}

TEST(OpenclSource, HashIsFnv1a64OfTheText) {
  // Test vectors of the FNV reference implementation.
  EXPECT_EQ(ocl::kernel_source_hash(""), "fnv1a64:cbf29ce484222325");
  EXPECT_EQ(ocl::kernel_source_hash("a"), "fnv1a64:af63dc4c8601ec8c");
  EXPECT_EQ(ocl::kernel_source_hash("foobar"), "fnv1a64:85944171f73967e8");
}

// Writes root/rel, creating its folders.
void write_tree_file(const std::filesystem::path& root, const std::string& rel,
                     const std::string& text) {
  const std::filesystem::path p = root / rel;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

TEST(OpenclSource, FlatteningFollowsTheDocumentedRules) {
  const std::filesystem::path root = test::scratch_dir() / "tree";
  write_tree_file(root, "backends/opencl/kernel/entry.cl",
                  "/* entry */\n"
                  "#include \"compat.h\"\n"
                  "#include \"kernel/geom/tri.h\"\n"
                  "  #  include \"compat.h\"\n"
                  "#include <stdio.h>\n"
                  "int x;\r\n");
  write_tree_file(root, "backends/opencl/kernel/compat.h", "#define C 1\n");
  // Beside the including file wins over core/.
  write_tree_file(root, "core/compat.h", "#error the include was resolved under core/\n");
  // A header in a subfolder of core/kernel, named from core/, and a cycle back through "../".
  write_tree_file(root, "core/kernel/geom/tri.h", "#include \"kernel/base/m.h\"\nfloat tri;\n");
  write_tree_file(root, "core/kernel/base/m.h", "#include \"../geom/tri.h\"\nfloat m;");
  const ocl::KernelSource s = ocl::flatten_kernel_tree(root, "backends/opencl/kernel/entry.cl");
  EXPECT_EQ(s.text,
            "#line 1 \"backends/opencl/kernel/entry.cl\"\n"
            "/* entry */\n"
            "#line 1 \"backends/opencl/kernel/compat.h\"\n"
            "#define C 1\n"
            "#line 3 \"backends/opencl/kernel/entry.cl\"\n"
            "#line 1 \"core/kernel/geom/tri.h\"\n"
            "#line 1 \"core/kernel/base/m.h\"\n"
            "#line 2 \"core/kernel/base/m.h\"\n"
            "float m;\n"
            "#line 2 \"core/kernel/geom/tri.h\"\n"
            "float tri;\n"
            "#line 4 \"backends/opencl/kernel/entry.cl\"\n"
            "#line 5 \"backends/opencl/kernel/entry.cl\"\n"
            "#include <stdio.h>\n"
            "int x;\n");
  EXPECT_EQ(s.hash, ocl::kernel_source_hash(s.text));
}

TEST(OpenclSource, MissingIncludeNamesFileAndLine) {
  const std::filesystem::path root = test::scratch_dir() / "tree";
  write_tree_file(root, "backends/opencl/kernel/entry.cl", "int a;\n#include \"kernel/x.h\"\n");
  write_tree_file(root, "core/kernel/x.h", "/* x */\n\n#include \"kernel/no_such.h\"\n");
  try {
    ocl::flatten_kernel_tree(root, "backends/opencl/kernel/entry.cl");
    FAIL() << "a missing include was accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "core/kernel/x.h:3: cannot find \"kernel/no_such.h\" beside the file or under "
                 "core/");
  }
}

TEST(OpenclSource, EnvironmentVariableSelectsRuntimeFlattening) {
  ::setenv("OCTRACE_KERNEL_SOURCE_DIR", OCTRACE_SOURCE_DIR, 1);
  const ocl::KernelSource s = ocl::kernel_source();
  ::unsetenv("OCTRACE_KERNEL_SOURCE_DIR");
  EXPECT_NE(s.origin, "embedded");
  EXPECT_EQ(s.hash, ocl::embedded_kernel_source().hash) << "the build is stale";
  EXPECT_EQ(ocl::kernel_source().origin, "embedded");

  ::setenv("OCTRACE_KERNEL_SOURCE_DIR", "/nonexistent/octrace", 1);
  try {
    ocl::kernel_source();
    ADD_FAILURE() << "a missing source tree was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("OCTRACE_KERNEL_SOURCE_DIR"), std::string::npos)
        << e.what();
  }
  ::unsetenv("OCTRACE_KERNEL_SOURCE_DIR");
}

// Every kernel header compiles alone as OpenCL C after OpenCL's compat.h and globals.h, as
// cmake/octrace_kernel_checks.cmake checks for host C++: a header that relies on an include chain
// it does not spell out, or uses C++ or a name OpenCL C reserves, fails here with its build log.
TEST(OpenclSource, EveryKernelHeaderBuildsAlone) {
  OCL_DEVICE_OR_SKIP();
  const std::filesystem::path root = OCTRACE_SOURCE_DIR;
  const std::string prelude =
      ocl::flatten_kernel_tree(root, "backends/opencl/kernel/compat.h").text +
      ocl::flatten_kernel_tree(root, "backends/opencl/kernel/globals.h").text;
  std::size_t headers = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root / "core" / "kernel")) {
    if (e.path().extension() != ".h") continue;
    const std::string rel = e.path().lexically_relative(root).generic_string();
    const std::string src = prelude + ocl::flatten_kernel_tree(root, rel).text;
    EXPECT_NO_THROW(ocl::build_program({}, src, "-cl-std=CL1.2")) << rel;
    ++headers;
  }
  EXPECT_GT(headers, 20u);
}
}  // namespace
}  // namespace octrace
