// The layering check of cmake/TerrafitLayering.cmake (docs/architecture.md: a module includes only what it
// links), run in CMake's script mode: on a small tree with one forbidden include, and on this project's tree
// with the module table its configuration wrote.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

struct CheckRun {
  int exit_code = -1;
  std::string output;
};

CheckRun check(const fs::path& root, const fs::path& modules) {
  const std::string cmd = std::string(TERRAFIT_CMAKE_COMMAND) + " -DROOT=" + root.string() +
                          " -DMODULES_FILE=" + modules.string() + " -P " + TERRAFIT_SOURCE_DIR +
                          "/cmake/TerrafitLayering.cmake 2>&1";
  CheckRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p)) r.output += buf.data();
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

void write(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

}  // namespace

TEST(BuildLayering, AnIncludeOfAModuleThatIsNotLinkedIsAnErrorNamingTheFileAndTheMissingLink) {
  const fs::path root = fs::temp_directory_path() / ("terrafit_layering_" + std::to_string(::getpid()));
  fs::remove_all(root);
  // io <- geo <- fit: fit may include geo (linked) and io (transitively) and error.h (io's); io may not
  // include geo.
  write(root / "modules.txt", "io:\ngeo: io\nfit: geo\n");
  write(root / "include/terrafit/error.h", "#pragma once\n");
  write(root / "include/terrafit/io/csv.h", "#pragma once\n#include \"terrafit/error.h\"\n");
  write(root / "include/terrafit/geo/foot.h", "#pragma once\n#include \"terrafit/io/csv.h\"\n");
  write(root / "src/fit/fit.cpp",
        "#include \"terrafit/geo/foot.h\"\n#include \"terrafit/io/csv.h\"\n#include \"terrafit/error.h\"\n");
  const CheckRun clean = check(root, root / "modules.txt");
  EXPECT_EQ(clean.exit_code, 0) << clean.output;
  write(root / "src/io/csv.cpp", "#include \"terrafit/io/csv.h\"\n  #include \"terrafit/geo/foot.h\"\n");
  const CheckRun bad = check(root, root / "modules.txt");
  EXPECT_NE(bad.exit_code, 0) << bad.output;
  EXPECT_NE(bad.output.find("src/io/csv.cpp: #include \"terrafit/geo/foot.h\", but io does not link geo"),
            std::string::npos)
      << bad.output;
  EXPECT_EQ(bad.output.find("fit.cpp"), std::string::npos) << bad.output;  // the allowed ones are not listed
  fs::remove_all(root);
}

TEST(BuildLayering, ThisProjectIncludesOnlyWhatEachModuleLinks) {
  const fs::path table = fs::path(TERRAFIT_BINARY_DIR) / "layering-modules.txt";
  ASSERT_TRUE(fs::exists(table)) << table << " is written at configure time";
  const CheckRun r = check(TERRAFIT_SOURCE_DIR, table);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("keeps it"), std::string::npos) << r.output;
}
