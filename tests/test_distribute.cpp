// One bake shared among processes (issue 21, docs/scaling.md): MPI ranks
// (`mpirun -n N aobox bake`) and farm shards (`bake --shard i/N` + `aobox
// merge`) must write the bytes the single-process bake writes, compared
// with cmp. The MPI tests are skipped, with a message, without MPI.
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.h"
#include "scenes.h"

namespace {

using aobox::test::CliRun;

// Open MPI refuses to run as root without these, and -n 3 on two cores
// needs --oversubscribe; CI runs as root in a container.
const std::string kMpiRun = std::string("env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ") +
                            AOBOX_MPIEXEC + " --oversubscribe -n ";

class Distribute : public ::testing::Test {
 protected:
  std::string dir = aobox::test::temp_dir("distribute");
  const std::string bunny = std::string(AOBOX_MESHES) + "/bunny.obj";
  const std::string cellar = std::string(AOBOX_MESHES) + "/cellar.obj";

  CliRun run(const std::string& args) { return aobox::test::run_aobox(AOBOX_BIN, dir, args); }
  CliRun mpi(int ranks, const std::string& args) {
    return aobox::test::run_aobox(kMpiRun + std::to_string(ranks) + " " + AOBOX_BIN, dir, args);
  }
  static bool same_bytes(const std::string& a, const std::string& b) {
    return std::system(("cmp " + a + " " + b).c_str()) == 0;
  }
  static uint64_t rays_traced(const std::string& report) {
    return nlohmann::json::parse(aobox::test::slurp(report)).at("rays_traced").get<uint64_t>();
  }
  // The single-process bake of `args` to `name`, then `ranks` MPI ranks'
  // bake, compared: the bytes, and the rays the reports count.
  void expect_ranks_match(const std::string& args, const std::string& name, std::initializer_list<int> rank_counts) {
    const std::string one = dir + "/one_" + name, one_report = dir + "/one_" + name + ".json";
    CliRun r = run("bake " + args + " -q -o " + one + " --report " + one_report);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (int n : rank_counts) {
      const std::string out = dir + "/ranks" + std::to_string(n) + "_" + name, report = out + ".json";
      CliRun m = mpi(n, "bake " + args + " -q --threads 1 -o " + out + " --report " + report);
      ASSERT_EQ(m.exit_code, 0) << m.err;
      EXPECT_TRUE(same_bytes(one, out)) << n << " ranks: " << args;
      EXPECT_EQ(rays_traced(report), rays_traced(one_report)) << n << " ranks: " << args;
    }
  }
  // --shard i/N for every i, merged, compared with the single-process bake.
  void expect_shards_match(const std::string& args, const std::string& name, int shards) {
    const std::string one = dir + "/one_" + name, merged = dir + "/merged_" + name;
    CliRun r = run("bake " + args + " -q -o " + one);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::string parts;
    for (int i = 0; i < shards; ++i) {
      const std::string part = dir + "/" + name + "_part" + std::to_string(i) + ".aobox";
      CliRun s =
          run("bake " + args + " -q --shard " + std::to_string(i) + "/" + std::to_string(shards) + " -o " + part);
      ASSERT_EQ(s.exit_code, 0) << s.err;
      parts += " " + part;
    }
    CliRun m = run("merge" + parts + " -o " + merged);
    ASSERT_EQ(m.exit_code, 0) << m.err;
    EXPECT_TRUE(same_bytes(one, merged)) << shards << " shards: " << args;
  }
  // Parts 0..2 of 3 of a Monte Carlo bunny bake.
  std::string bunny_part(int i, const std::string& extra = "") {
    const std::string part = dir + "/bunny" + (extra.empty() ? "" : "_other") + std::to_string(i) + ".aobox";
    CliRun s = run("bake " + bunny + " --rays 8 -q" + extra + " --shard " + std::to_string(i) + "/3 -o " + part);
    EXPECT_EQ(s.exit_code, 0) << s.err;
    return part;
  }
};

#define SKIP_WITHOUT_MPI()                \
  if (std::string(AOBOX_MPIEXEC).empty()) \
  GTEST_SKIP() << "aobox was built without MPI (AOBOX_MPI off or libopenmpi-dev absent): MPI tests skipped"

TEST_F(Distribute, MpiRanksBakeTheBytesOfOneProcessMonteCarlo) {
  SKIP_WITHOUT_MPI();
  expect_ranks_match(bunny + " --rays 16", "mc.ply", {2, 3});
}

TEST_F(Distribute, MpiRanksBakeTheBytesOfOneProcessCacheBoxes) {
  SKIP_WITHOUT_MPI();
  // The bunny alone the cache would bake by Monte Carlo (direct_threshold): its boxes are under test.
  expect_ranks_match(bunny + " --method cache --direct-threshold 0", "cache.ply", {2, 3});
  expect_ranks_match(bunny + " --method cache --direct-threshold 0 --distance 10%", "cache_d.ply", {3});
}

TEST_F(Distribute, MpiRanksBakeTheBytesOfOneProcessCacheDirect) {
  SKIP_WITHOUT_MPI();
  expect_ranks_match(bunny + " --method cache", "direct.ply", {2});
}

TEST_F(Distribute, MpiRanksBakeTheBytesOfOneProcessLightmaps) {
  SKIP_WITHOUT_MPI();
  expect_ranks_match(cellar + " --texels 64 --rays 16", "mc.exr", {2, 3});
  expect_ranks_match(cellar + " --texels 256 --distance 10% --method cache", "cache.exr", {2, 3});
}

TEST_F(Distribute, MpiReportCountsEachRanksPoints) {
  SKIP_WITHOUT_MPI();
  const std::string out = dir + "/r.ply", report = dir + "/r.json";
  CliRun m = mpi(2, "bake " + bunny + " --rays 8 -q --threads 1 -o " + out + " --report " + report);
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const nlohmann::json j = nlohmann::json::parse(aobox::test::slurp(report));
  ASSERT_EQ(j.at("ranks"), 2);
  ASSERT_EQ(j.at("per_rank").size(), 2u);
  const uint64_t vertices = j.at("mesh").at("vertices");
  uint64_t sum = 0;
  for (const auto& rank : j.at("per_rank")) {
    const uint64_t points = rank.at("points");
    EXPECT_LE(points, vertices / 2 + 1);  // an equal share each
    EXPECT_GE(points, vertices / 2);
    EXPECT_GT(double(rank.at("seconds")), 0.0);
    EXPECT_GT(double(rank.at("exchange_bytes")), 0.0);
    sum += points;
  }
  EXPECT_EQ(sum, vertices);
}

TEST_F(Distribute, MpiFailingRanksStopTheJobWithTheirRankAndNoOutput) {
  SKIP_WITHOUT_MPI();
  const std::string bad = dir + "/bad.obj", out = dir + "/never.ply";
  aobox::test::write_text(bad, "v 0 0 0\nf 1 2 3\n");
  CliRun m = mpi(2, "bake " + bad + " -q -o " + out);
  EXPECT_NE(m.exit_code, 0);
  EXPECT_NE(m.err.find("aobox error: rank "), std::string::npos) << m.err;
  EXPECT_FALSE(aobox::test::file_exists(out));
}

TEST_F(Distribute, MpiRunsOnlyTheBake) {
  SKIP_WITHOUT_MPI();
  CliRun m = mpi(2, "info " + bunny);
  EXPECT_NE(m.exit_code, 0);
  EXPECT_NE(m.err.find("only `aobox bake` runs under mpirun"), std::string::npos) << m.err;
  CliRun s = mpi(2, "bake " + bunny + " --shard 0/2 -q -o " + dir + "/p.aobox");
  EXPECT_NE(s.exit_code, 0);
  EXPECT_NE(s.err.find("--shard divides the work between separate runs"), std::string::npos) << s.err;
}

TEST_F(Distribute, ShardsMergeToTheBytesOfOneProcess) {
  expect_shards_match(bunny + " --rays 16", "mc.ply", 3);
  expect_shards_match(bunny + " --method cache --direct-threshold 0", "cache.ply", 3);
  expect_shards_match(bunny + " --method cache", "direct.ply", 2);
  expect_shards_match(cellar + " --texels 64 --rays 16", "mc.exr", 2);
  expect_shards_match(cellar + " --texels 64 --method cache", "cache.exr", 3);
}

TEST_F(Distribute, MergeRefusesAMissingShare) {
  const std::string p0 = bunny_part(0), p2 = bunny_part(2), out = dir + "/m.ply";
  CliRun m = run("merge " + p0 + " " + p2 + " -o " + out);
  EXPECT_EQ(m.exit_code, 3) << m.err;
  EXPECT_NE(m.err.find("share 1/3 is missing"), std::string::npos) << m.err;
  EXPECT_FALSE(aobox::test::file_exists(out));
}

TEST_F(Distribute, MergeRefusesADuplicatedShare) {
  const std::string p0 = bunny_part(0), p1 = bunny_part(1), p2 = bunny_part(2), out = dir + "/m.ply";
  const std::string copy = dir + "/copy.aobox";
  ASSERT_EQ(std::system(("cp " + p1 + " " + copy).c_str()), 0);
  CliRun m = run("merge " + p0 + " " + p1 + " " + copy + " " + p2 + " -o " + out);
  EXPECT_EQ(m.exit_code, 3) << m.err;
  EXPECT_NE(m.err.find("duplicates share 1/3"), std::string::npos) << m.err;
  EXPECT_FALSE(aobox::test::file_exists(out));
}

TEST_F(Distribute, MergeRefusesAForeignPart) {
  const std::string p0 = bunny_part(0), p1 = bunny_part(1), out = dir + "/m.ply";
  const std::string other_options = bunny_part(2, " --seed 7");
  CliRun m = run("merge " + p0 + " " + p1 + " " + other_options + " -o " + out);
  EXPECT_EQ(m.exit_code, 3) << m.err;
  EXPECT_NE(m.err.find("is a part of another bake"), std::string::npos) << m.err;
  EXPECT_FALSE(aobox::test::file_exists(out));
  const std::string teapot = dir + "/teapot2.aobox";
  CliRun t = run("bake " + std::string(AOBOX_MESHES) + "/teapot.obj --rays 8 -q --shard 2/3 -o " + teapot);
  ASSERT_EQ(t.exit_code, 0) << t.err;
  CliRun f = run("merge " + p0 + " " + p1 + " " + teapot + " -o " + out);
  EXPECT_EQ(f.exit_code, 3) << f.err;
  EXPECT_NE(f.err.find("another mesh"), std::string::npos) << f.err;
  EXPECT_FALSE(aobox::test::file_exists(out));
}

}  // namespace
