// selectOutputs (what `process --outputs` accepts) and writeOutputs with a selection.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <stdexcept>

#include "msstereo/outputs.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/traversability.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

using Names = std::vector<std::string>;

TEST(OutputSelection, NamesStemsAndGroupsInOutputOrderWithTheReport) {
  EXPECT_EQ(msstereo::selectOutputs("all", "--outputs"), msstereo::outputFileNames());
  EXPECT_EQ(msstereo::selectOutputs("disparity", "--outputs"),
            (Names{"disparity.pfm", "disparity.png", "report.json"}));
  // A name given twice, or through its stem and its file name, is written once, in the order of
  // outputFileNames() whatever the order asked.
  EXPECT_EQ(msstereo::selectOutputs("ndvi.tiff,disparity16,disparity16.png,ndvi", "--outputs"),
            (Names{"disparity16.png", "ndvi.tiff", "report.json"}));
  EXPECT_EQ(msstereo::selectOutputs("clouds", "--outputs"),
            (Names{"cloud_classified.pcd", "cloud_classified.ply", "cloud_rgb.pcd", "cloud_rgb.ply",
                   "report.json"}));
  EXPECT_EQ(msstereo::selectOutputs("ply", "--outputs"),
            (Names{"cloud_classified.ply", "cloud_rgb.ply", "report.json"}));
  EXPECT_EQ(msstereo::selectOutputs("pcd,report", "--outputs"),
            (Names{"cloud_classified.pcd", "cloud_rgb.pcd", "report.json"}));
  const Names pictures = msstereo::selectOutputs("pictures", "--outputs");
  ASSERT_EQ(pictures.size(), 8u);  // seven .png and the report
  for (const std::string& n : pictures)
    EXPECT_TRUE(n == "report.json" || n.substr(n.size() - 4) == ".png") << n;
  // A stem is the whole name before the extension: traversability is not traversability_classes.
  EXPECT_EQ(
      msstereo::selectOutputs("traversability", "--outputs"),
      (Names{"report.json", "traversability.png", "traversability.pgm", "traversability.yaml"}));
}

TEST(OutputSelection, AnEntryThatIsNoOutputIsRefusedByName) {
  for (const std::string list : {"disparity,clod_rgb", "", "disparity,", ",disparity",
                                 "Disparity.pfm", "disparity .pfm", "*.png", "cloud"}) {
    try {
      msstereo::selectOutputs(list, "process: --outputs");
      ADD_FAILURE() << "accepted '" << list << "'";
    } catch (const msstereo::InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("process: --outputs"), std::string::npos) << m;
      EXPECT_NE(m.find("accepted:"), std::string::npos) << m;
      EXPECT_NE(m.find("cloud_rgb.ply"), std::string::npos) << m;
    }
  }
}

class OutputSelectionFiles : public msstereo::test::TempDirTest {};

TEST_F(OutputSelectionFiles, WriteOutputsWritesTheSelectionOnlyAndRefusesOtherNames) {
  cv::Mat rgb(48, 64, CV_8UC3), nir(48, 64, CV_8UC1);
  cv::RNG rng(5);
  rng.fill(rgb, cv::RNG::UNIFORM, 0, 256);
  rng.fill(nir, cv::RNG::UNIFORM, 0, 256);
  msstereo::Config config;
  config.max_disparity = 8;
  msstereo::PipelineResult r = msstereo::Pipeline(config).run(rgb, nir, true);
  const msstereo::StereoGeometry g;
  msstereo::addTraversability(r, g, config.traversability);
  const std::string dir = (dir_ / "out").string();
  msstereo::writeOutputs(dir, r, g, 8, "{}\n", {}, {"confidence.pfm", "report.json"});
  std::set<std::string> present;
  for (const auto& e : fs::directory_iterator(dir)) present.insert(e.path().filename().string());
  EXPECT_EQ(present, (std::set<std::string>{"confidence.pfm", "report.json"}));
  EXPECT_THROW(msstereo::writeOutputs(dir, r, g, 8, "{}\n", {}, {"confidence"}),
               std::invalid_argument);
  present.clear();
  for (const auto& e : fs::directory_iterator(dir)) present.insert(e.path().filename().string());
  EXPECT_EQ(present, (std::set<std::string>{"confidence.pfm", "report.json"}));
}

}  // namespace
