// `inspectmap batch` end to end on Snakemake: the small batch (the real fr1/xyz slice
// beside ORB-SLAM3's output, a simulated office run; RGB-D with and without its dense
// term, 2 repeats), a re-run that skips everything, a failing system that fails only its
// row, bad batch files, no snakemake, and a Slurm cluster that does not answer.
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_runner.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using test::ReadText;
using test::RunCli;
using test::TempDir;
using test::WriteText;

const std::string kSource = INSPECTMAP_SOURCE_DIR;

std::string Env() { return "INSPECTMAP_SHARED_DATA=" + test::SharedDataDir().string(); }

bool Has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(BatchCli, SmallBatchTableReportRerunAndAFailedRow) {
  IM_REQUIRE_SHARED_DATA("baselines/orbslam3/tum_fr1_xyz_first37_rgbd");
  TempDir dir;
  const std::string out = (dir / "b").string();
  const auto r = RunCli("batch " + kSource + "/pipelines/batch/small.yaml --out " + out + " --cores 2", Env());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(Has(r.out, "8 runs (0 failed)")) << r.out;
  const std::string table = ReadText(dir / "b/compare/table.md");
  // The rows, the baseline ingested as written, best in bold.
  EXPECT_TRUE(Has(table, "| tum_fr1_xyz_first37_rgbd | 0.0052 (Δ 0.0000) | **0.0050 (Δ 0.0000)** | 0.0054 |"))
      << table;
  EXPECT_TRUE(Has(table, "| office_6s |")) << table;
  const std::string page = ReadText(dir / "b/report/index.html");
  EXPECT_TRUE(Has(page, "8 runs (2 repeats), 8 ok, 0 failed")) << page;
  EXPECT_TRUE(fs::exists(dir / "b/report/table.png"));
  EXPECT_TRUE(fs::exists(dir / "b/runs/office_6s/rgbd_dense/run2/eval/metrics.json"));

  // Again: nothing to do.
  const auto again = RunCli("batch " + kSource + "/pipelines/batch/small.yaml --out " + out, Env());
  EXPECT_EQ(again.code, 0) << again.out;
  EXPECT_TRUE(Has(again.out, "Nothing to be done")) << again.out;

  // A system that cannot run on these data sets (stereo needs two cameras) fails its
  // row only; the table and the page are still written, the exit code says so.
  WriteText(dir / "fail.yaml",
            "name: fail\n"
            "datasets:\n"
            "  - name: tum_fr1_xyz_first37_rgbd\n"
            "    path: ${INSPECTMAP_SHARED_DATA}/tum/rgbd_dataset_freiburg1_xyz\n"
            "    reference: groundtruth.txt\n"
            "systems:\n"
            "  - name: rgbd\n"
            "    pipeline: " + kSource + "/pipelines/batch/track_eval.yaml\n"
            "    set: [system=rgbd]\n"
            "  - name: stereo\n"
            "    pipeline: " + kSource + "/pipelines/batch/track_eval.yaml\n"
            "    set: [system=stereo]\n");
  const auto f = RunCli("batch " + (dir / "fail.yaml").string() + " --out " + (dir / "f").string(), Env());
  EXPECT_EQ(f.code, 1) << f.out;
  EXPECT_TRUE(Has(f.out, "2 runs (1 failed)")) << f.out;
  const std::string ft = ReadText(dir / "f/compare/table.md");
  EXPECT_TRUE(Has(ft, "stereo / tum_fr1_xyz_first37_rgbd run 1: missing")) << ft;
  EXPECT_TRUE(Has(ReadText(dir / "f/report/index.html"), "failed (exit 1)"));
}

TEST(BatchCli, BadBatchFilesFailBeforeAnyJob) {
  TempDir dir;
  WriteText(dir / "a.yaml",
            "name: a\n"
            "datasets:\n"
            "  - name: x\n"
            "    path: /no/such/folder\n"
            "    reference: gt.txt\n"
            "systems:\n"
            "  - name: s\n"
            "    pipeline: " + kSource + "/pipelines/batch/track_eval.yaml\n");
  auto r = RunCli("batch " + (dir / "a.yaml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(Has(r.out, "a.yaml:4: data set 'x': no such folder /no/such/folder")) << r.out;
  EXPECT_FALSE(fs::exists(dir / "o"));

  WriteText(dir / "b.yaml",
            "name: b\n"
            "datasets:\n"
            "  - name: x\n"
            "    simulate: " + kSource + "/configs/sim/office_desk_handheld.yaml\n"
            "    reference: groundtruth.txt\n"
            "systems:\n"
            "  - name: s\n"
            "    pipeline: " + kSource + "/pipelines/batch/track_eval.yaml\n"
            "    datasets: [x, y]\n"
            "    colour: red\n");
  r = RunCli("batch " + (dir / "b.yaml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(Has(r.out, "b.yaml:10: unknown key 'colour' in a system")) << r.out;
  WriteText(dir / "c.yaml", ReadText(dir / "b.yaml").substr(0, ReadText(dir / "b.yaml").find("    colour")));
  r = RunCli("batch " + (dir / "c.yaml").string() + " --out " + (dir / "o").string());
  EXPECT_TRUE(Has(r.out, "c.yaml:9: system 's' names unknown data set 'y'")) << r.out;
  WriteText(dir / "d.yaml", "name: d\ndatasets: [\n");
  r = RunCli("batch " + (dir / "d.yaml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(Has(r.out, "d.yaml:")) << r.out;

  // A valid batch, but no snakemake / no Slurm.
  WriteText(dir / "ok.yaml", ReadText(dir / "c.yaml").substr(0, ReadText(dir / "c.yaml").find("    datasets: [x, y]")));
  r = RunCli("batch " + (dir / "ok.yaml").string() + " --out " + (dir / "o").string() +
             " --snakemake /no/snakemake");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(Has(r.out, "'/no/snakemake' does not run")) << r.out;
  r = RunCli("batch " + (dir / "ok.yaml").string() + " --out " + (dir / "o").string() + " --slurm --dry-run",
             "PATH=/usr/bin:/bin SLURM_CONF=/nonexistent");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(Has(r.out, "the Slurm cluster does not answer")) << r.out;
  r = RunCli("batch " + (dir / "ok.yaml").string() + " --out " + (dir / "o").string() +
                 " --slurm --local-fallback --dry-run",
             "SLURM_CONF=/nonexistent");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(Has(r.out, "note: Slurm did not answer: ran locally")) << r.out;
}

}  // namespace
}  // namespace inspectmap
