// The documentation cites only files that are in the repository, and the
// quick start builds every program the README tells a user to run.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "support/TestPaths.hpp"

namespace sinew {
namespace {

namespace fs = std::filesystem;

std::string text_of(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<fs::path> documents() {
  std::vector<fs::path> out = {test::source_dir() / "README.md"};
  for (const auto& e : fs::directory_iterator(test::source_dir() / "docs")) {
    if (e.path().extension() == ".md")
      out.push_back(e.path());
  }
  return out;
}

// A path into the tree: a top-level directory, then a file with an
// extension or a directory written with its trailing slash. "a/.../b" is
// shorthand and {x,y} a choice of names: both expand before the check.
TEST(Docs, EveryFileTheyCiteExists) {
  const std::regex path(
      R"((?:^|[^\w/.-])((?:\.\./)*(?:configs|scripts|docs|tests|master|worker|common|proto|python|bench|docker|notes|seeds|shared|\.ci)/[\w./{},-]*(?:\.\w+|/)))");
  for (const fs::path& doc : documents()) {
    const std::string text = text_of(doc);
    for (auto it = std::sregex_iterator(text.begin(), text.end(), path);
         it != std::sregex_iterator(); ++it) {
      std::string cited = (*it)[1];
      if (cited.find("...") != std::string::npos || cited.find("NNNNN") != std::string::npos)
        continue;
      std::vector<std::string> names = {cited};
      if (const auto open = cited.find('{'); open != std::string::npos) {
        const auto close = cited.find('}', open);
        ASSERT_NE(close, std::string::npos) << doc << ": " << cited;
        names.clear();
        std::stringstream alternatives(cited.substr(open + 1, close - open - 1));
        for (std::string a; std::getline(alternatives, a, ',');)
          names.push_back(cited.substr(0, open) + a + cited.substr(close + 1));
      }
      for (const auto& name : names) {
        EXPECT_TRUE(fs::exists(test::source_dir() / name))
            << doc.filename() << " cites " << name << ", which is not in the repository";
      }
    }
  }
}

TEST(Docs, TheQuickStartBuildsEveryProgramTheReadmeRuns) {
  const std::string script = text_of(test::source_dir() / "scripts" / "quickstart.sh");
  const std::string readme = text_of(test::source_dir() / "README.md");
  const std::regex program(R"(build/release/(?:master|worker)/([\w-]+))");
  int programs = 0;
  for (auto it = std::sregex_iterator(readme.begin(), readme.end(), program);
       it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1];
    EXPECT_TRUE(std::regex_search(script, std::regex("--target[^\\n]* " + name + "( |\\n)")))
        << "the README runs " << name << ", which scripts/quickstart.sh does not build";
    ++programs;
  }
  EXPECT_GE(programs, 3);
}

}  // namespace
}  // namespace sinew
