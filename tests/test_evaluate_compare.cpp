// msstereo_compare on a crafted case: a textured pair shifted by a known disparity, so every
// matcher must find it; checks the table, the JSON, the ratio column and the error handling.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "msstereo/io.hpp"
#include "test_support.hpp"

namespace {

class CompareToolTest : public msstereo::test::TempDirTest {
 protected:
  int run(const std::string& args, std::string* out = nullptr, std::string* err = nullptr) const {
    const std::string o = path("stdout.txt"), e = path("stderr.txt");
    const int status =
        std::system((msstereo::test::shellQuote(MSSTEREO_COMPARE) + " " + args + " >" +
                     msstereo::test::shellQuote(o) + " 2>" + msstereo::test::shellQuote(e))
                        .c_str());
    if (out) *out = msstereo::test::readText(o);
    if (err) *err = msstereo::test::readText(e);
    return (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  }
};

TEST_F(CompareToolTest, CraftedShiftIsFoundByEveryMatcher) {
  // Scene 206x96 of smooth random colour; left pixel x sees scene column x, right pixel x' sees
  // column x' + 6, so the match of left x is right x - 6: disparity 6 everywhere.
  constexpr int kW = 200, kH = 96, kD = 6;
  cv::RNG rng(3);
  cv::Mat coarse(kH / 4, (kW + kD) / 4 + 1, CV_8UC3), scene;
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 256);
  cv::resize(coarse, scene, cv::Size(kW + kD, kH), 0, 0, cv::INTER_CUBIC);
  const cv::Mat left = scene(cv::Rect(0, 0, kW, kH)).clone(),
                right = scene(cv::Rect(kD, 0, kW, kH)).clone();
  ASSERT_TRUE(cv::imwrite(path("left.png"), left));
  ASSERT_TRUE(cv::imwrite(path("right.png"), right));
  cv::Mat gt(kH, kW, CV_32FC1, cv::Scalar(float(kD)));
  // Not scored: the left band without a match and a 10 px border, where the matchers' windows
  // (msstereo's area descriptor: radius 7) leave the image.
  gt.setTo(std::numeric_limits<float>::infinity());
  gt(cv::Rect(24, 10, kW - 34, kH - 20)).setTo(float(kD));
  msstereo::writePfm(path("gt.pfm"), gt);

  std::string out, err;
  const std::string spec =
      "shift6," + path("left.png") + "," + path("right.png") + "," + path("gt.pfm") + ",0,16";
  ASSERT_EQ(run("--no-default-cases --case " + msstereo::test::shellQuote(spec) +
                    " --methods cpu,sgbm,census --runs 1 --json " +
                    msstereo::test::shellQuote(path("r.json")) + " --markdown " +
                    msstereo::test::shellQuote(path("r.md")),
                &out, &err),
            0)
      << err;
  const auto j = nlohmann::json::parse(msstereo::test::readText(path("r.json")));
  ASSERT_EQ(j.size(), 3u);
  const char* methods[] = {"msstereo cpu", "OpenCV StereoSGBM", "OpenCV census (StereoBinarySGBM)"};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(j[i]["method"], methods[i]);
    EXPECT_EQ(j[i]["all"]["known"], (kW - 34) * (kH - 20));
    EXPECT_LT(j[i]["all"]["bad2"].get<double>(), 5.0) << methods[i];
    EXPECT_GT(j[i]["median_ms"].get<double>(), 0.0);
  }
  EXPECT_NE(out.find("shift6"), std::string::npos) << out;
  const std::string md = msstereo::test::readText(path("r.md"));
  EXPECT_NE(md.find("| shift6 | msstereo cpu |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 1.00 |"), std::string::npos) << md;  // ratio of msstereo cpu to itself
}

TEST_F(CompareToolTest, BadCaseIsAnInputError) {
  std::string err;
  EXPECT_EQ(run("--no-default-cases --case only,three,fields", nullptr, &err), 2);
  EXPECT_NE(err.find("NAME,LEFT,RIGHT,GT,GT_SCALE,MAX_D"), std::string::npos) << err;
  EXPECT_EQ(run("--no-default-cases --case " +
                    msstereo::test::shellQuote("x," + path("none.png") + "," + path("none.png") +
                                               "," + path("none.pfm") + ",0,16"),
                nullptr, &err),
            2);
  EXPECT_NE(err.find(path("none.pfm")), std::string::npos) << err;
  EXPECT_EQ(run("--methods cpu,magic --no-default-cases --case " +
                    msstereo::test::shellQuote("x,a,b,c,0,16"),
                nullptr, &err),
            2);
  EXPECT_NE(err.find("magic"), std::string::npos) << err;
  EXPECT_EQ(run("--runs 0", nullptr, &err), 2);
  EXPECT_NE(err.find("--runs"), std::string::npos) << err;
}

}  // namespace
