// No tool ever destroys one of its inputs or leaves a partial result (tools/lib/output_plan.hpp):
// every data-loss case of issue 10 refused with exit 2 and the input unchanged byte for byte;
// symlinks, FIFOs and /dev/stdout written through, not replaced; a failed run leaves no output.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tool_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using OutputSafety = tool_test::ScratchTest;
using tool_test::RunTool;
using tool_test::RunToolCaptured;

const std::string kBvh = BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh";
const std::string kBap = BONESTREAM_SOURCE_DIR "/data/cmu_01_01_walk.bap";
const std::string kGlb = BONESTREAM_SHARED_DATA "/gltf/Testwuson.glb";

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Files in `dir` other than the ones a test put there (leftover staging files show up here).
size_t Entries(const fs::path& dir) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

class Refusal : public OutputSafety {
 protected:
  // Copies `source` to the scratch folder as `name`, runs `args` (with {} replaced by the copy's
  // path) and checks: exit 2, the message names the clash, the copy is unchanged, nothing else
  // was created.
  void ExpectRefused(const std::string& source, const std::string& name, const std::string& args_template) {
    const std::string in = Path(name);
    fs::copy_file(source, in, fs::copy_options::overwrite_existing);
    const std::string before = Slurp(in);
    const size_t entries = Entries(dir_);
    std::string args = args_template;
    for (size_t p; (p = args.find("{}")) != std::string::npos;) args.replace(p, 2, in);
    const auto r = RunToolCaptured(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("same file"), std::string::npos) << r.out;
    EXPECT_EQ(Slurp(in), before) << args;
    EXPECT_EQ(Entries(dir_), entries) << args << ": a refused run created a file";
  }
};

TEST_F(Refusal, EveryDataLossCaseOfTheIssue) {
  ExpectRefused(kBvh, "walk.bvh", "bap_encode {} -o " + Path("w.bba") + " --stats {}");
  ExpectRefused(kBap, "wb.bap", "bap_encode {} -o " + Path("wb.fba") + " --recon {}");
  ExpectRefused(kBap, "wb.bap", "bap_encode {} -o " + Path("wb.bba") + " --recon {}");
  ExpectRefused(kGlb, "h.glb", "sb_pose {} --time .5 -o {}");
  ExpectRefused(kGlb, "h.glb", "sb_pose {} --weights {}");
  ExpectRefused(kGlb, "h.glb", "sb_convert {} -o {}");
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("w.bba")), 0);
  ExpectRefused(Path("w.bba"), "w2.bba", "bba_decode {} -o " + Path("w.bvh") + " --stats {}");
  ExpectRefused(Path("w.bba"), "w2.bba", "bba_decode {} -o {}");
}

TEST_F(Refusal, SameFileByAnotherNameIsTheSameFile) {
  const std::string in = Path("walk.bvh");
  fs::copy_file(kBvh, in);
  fs::create_symlink(in, Path("link.bvh"));
  fs::create_hard_link(in, Path("hard.bvh"));
  const std::string before = Slurp(in);
  for (const std::string& other : {Path("link.bvh"), Path("hard.bvh"), dir_.string() + "/./walk.bvh",
                                   dir_.string() + "/sub/../walk.bvh"}) {
    fs::create_directories(dir_ / "sub");
    const auto r = RunToolCaptured("bap_encode " + in + " -o " + Path("w.bba") + " --stats " + other);
    EXPECT_EQ(r.code, 2) << other << "\n" << r.out;
    EXPECT_EQ(Slurp(in), before) << other;
    EXPECT_FALSE(fs::exists(Path("w.bba")));
  }
}

TEST_F(OutputSafety, TwoOutputsOnOneFileAreRefused) {
  // --recon equal to -o used to leave BAP text in the stream
  const auto r = RunToolCaptured("bap_encode " + kBap + " -o " + Path("wb.fba") + " --recon " + Path("wb.fba"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("same file as the output"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(Path("wb.fba")));
  // a new file named twice (compared by resolved path: nothing exists yet)
  EXPECT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("a.bba") + " --stats " + dir_.string() + "/./a.bba"), 2);
  EXPECT_EQ(Entries(dir_), 0u);
  // /dev/null may take several outputs: nothing is lost there
  EXPECT_EQ(RunTool("bap_encode " + kBap + " -o " + Path("wb.fba") + " --recon /dev/null --stats /dev/null"), 0);
  EXPECT_TRUE(fs::exists("/dev/null") && fs::is_character_file("/dev/null"));
}

TEST_F(OutputSafety, DevStdoutIsWrittenThroughNotReplaced) {
  struct stat before {};
  ASSERT_EQ(::lstat("/dev/stdout", &before), 0);
  const auto r = RunToolCaptured("bap_encode " + kBvh + " -o " + Path("w.bba") + " --stats /dev/stdout");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"frames\": 600"), std::string::npos) << r.out;
  struct stat after {};
  ASSERT_EQ(::lstat("/dev/stdout", &after), 0);
  EXPECT_EQ(S_ISLNK(before.st_mode), S_ISLNK(after.st_mode));
  EXPECT_FALSE(S_ISREG(after.st_mode)) << "/dev/stdout became a regular file";
  // "-" is standard output too
  const auto d = RunToolCaptured("bba_decode " + Path("w.bba") + " -o " + Path("w.bvh") + " --stats -");
  ASSERT_EQ(d.code, 0) << d.out;
  EXPECT_NE(d.out.find("\"frames\": 600"), std::string::npos) << d.out;
}

TEST_F(OutputSafety, FifoIsWrittenThrough) {
  const std::string fifo = Path("stats.fifo"), copy = Path("copy.json");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string cmd = "cat " + fifo + " > " + copy + " & " + std::string(BONESTREAM_BIN_DIR) + "/bap_encode " + kBvh + " -o " +
                          Path("w.bba") + " --stats " + fifo + " 2>/dev/null; rc=$?; wait; exit $rc";
  const int rc = std::system(("sh -c '" + cmd + "'").c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 0);
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced";
  const auto j = nlohmann::json::parse(Slurp(copy));
  EXPECT_EQ(j["frames"].get<int>(), 600);
}

TEST_F(OutputSafety, SymlinkedOutputKeepsTheLink) {
  std::ofstream(Path("target.json")) << "old";
  fs::create_symlink(Path("target.json"), Path("link.json"));
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("w.bba") + " --stats " + Path("link.json")), 0);
  EXPECT_TRUE(fs::is_symlink(Path("link.json")));
  EXPECT_EQ(nlohmann::json::parse(Slurp(Path("target.json")))["frames"].get<int>(), 600);
}

TEST_F(OutputSafety, FailedRunLeavesNoOutput) {
  // the stats folder does not exist: exit 3 before anything is written, no .bba left
  auto r = RunToolCaptured("bap_encode " + kBvh + " -o " + Path("w.bba") + " --stats " + Path("nodir/s.json"));
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("nodir"), std::string::npos);
  EXPECT_EQ(Entries(dir_), 0u);
  // sb_pose: the weights are ready before the pose fails; neither is written
  r = RunToolCaptured("sb_pose " + kGlb + " --weights " + Path("w.csv") + " --time 0.1 --animation 99 -o " + Path("p.obj"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(Entries(dir_), 0u) << "a failed run left a file (or a staging file)";
  // an existing output is untouched by a failed run
  std::ofstream(Path("p.obj")) << "keep";
  EXPECT_NE(RunTool("sb_pose " + kGlb + " --time 0.1 --animation 99 -o " + Path("p.obj")), 0);
  EXPECT_EQ(Slurp(Path("p.obj")), "keep");
  EXPECT_EQ(Entries(dir_), 1u);
}

TEST_F(OutputSafety, NoOverwriteRefusesAndYesReplaces) {
  std::ofstream(Path("w.bba")) << "precious";
  auto r = RunToolCaptured("bap_encode -n " + kBvh + " -o " + Path("w.bba"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("already exists"), std::string::npos) << r.out;
  EXPECT_EQ(Slurp(Path("w.bba")), "precious");
  EXPECT_EQ(RunTool("bap_encode --no-overwrite " + kBvh + " -o " + Path("new.bba")), 0);  // a new file is fine
  EXPECT_EQ(RunTool("bap_encode -y " + kBvh + " -o " + Path("w.bba")), 0);
  EXPECT_NE(Slurp(Path("w.bba")), "precious");
  EXPECT_EQ(RunTool("bap_encode -n -y " + kBvh + " -o " + Path("x.bba")), 2);  // contradictory
  EXPECT_EQ(Entries(dir_), 2u);  // w.bba, new.bba: no staging files left
}

}  // namespace
