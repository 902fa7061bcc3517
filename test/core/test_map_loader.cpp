#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "rl2/map_loader.h"

namespace fs = std::filesystem;
using rl2::MapLoadError;
using rl2::OccupancyGrid;

namespace {

class MapLoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rl2_map_loader_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& content) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << content;
    return p.string();
  }

  /// Binary PGM (P5) with the given rows (row 0 = top of the image).
  std::string writePgm(const std::string& name, const std::vector<std::vector<uint8_t>>& rows) {
    std::string s = "P5\n" + std::to_string(rows[0].size()) + " " + std::to_string(rows.size()) + "\n255\n";
    for (const auto& r : rows) s.append(r.begin(), r.end());
    return write(name, s);
  }

  std::string yaml(const std::string& image, const std::string& extra = "",
                   const std::string& negate = "0", const std::string& res = "0.05") {
    return "image: " + image + "\nresolution: " + res + "\norigin: [-1.0, 2.0, 0.0]\nnegate: " +
           negate + "\noccupied_thresh: 0.65\nfree_thresh: 0.196\n" + extra;
  }

  /// Expects loadMap to throw MapLoadError mentioning both `file` and `words`.
  void expectError(const std::string& yaml_path, const std::string& file, const std::string& words) {
    try {
      rl2::loadMap(yaml_path);
      ADD_FAILURE() << "no error for " << yaml_path;
    } catch (const MapLoadError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file), std::string::npos) << what;
      EXPECT_NE(what.find(words), std::string::npos) << what;
    }
  }

  fs::path dir_;
};

// Pixel values straddling the default thresholds: p = (255 - v) / 255.
// v=0 -> p=1 (occ); v=88 -> p=0.655 (occ); v=90 -> p=0.647 (unknown);
// v=205 -> p=0.196 (unknown, not < 0.196); v=206 -> p=0.192 (free); v=254 -> free.
const std::vector<std::vector<uint8_t>> kRows = {{0, 88, 90}, {205, 206, 254}};

}  // namespace

TEST_F(MapLoaderTest, TrinaryRulesAndRowOrder) {
  writePgm("m.pgm", kRows);
  const std::string y = write("m.yaml", yaml("m.pgm"));
  rl2::MapMetadata meta;
  const OccupancyGrid g = rl2::loadMap(y, &meta);
  ASSERT_EQ(g.width(), 3);
  ASSERT_EQ(g.height(), 2);
  EXPECT_DOUBLE_EQ(g.resolution(), 0.05);
  EXPECT_DOUBLE_EQ(g.origin().x, -1.0);
  EXPECT_DOUBLE_EQ(g.origin().y, 2.0);
  // Image row 0 (top) is grid row 1.
  EXPECT_EQ(g.at(0, 1), 100);
  EXPECT_EQ(g.at(1, 1), 100);
  EXPECT_EQ(g.at(2, 1), -1);
  EXPECT_EQ(g.at(0, 0), -1);
  EXPECT_EQ(g.at(1, 0), 0);
  EXPECT_EQ(g.at(2, 0), 0);
  EXPECT_EQ(meta.mode, rl2::MapMode::kTrinary);
  EXPECT_EQ(fs::path(meta.image_path), dir_ / "m.pgm");
}

TEST_F(MapLoaderTest, NegateInvertsPixels) {
  writePgm("m.pgm", kRows);
  const OccupancyGrid g = rl2::loadMap(write("m.yaml", yaml("m.pgm", "", "1")));
  // negated: c = 255 - v, p = v / 255. v=0 -> free, v=254 -> occ, v=205 -> 0.804 occ,
  // v=90 -> 0.353 unknown, v=88 -> 0.345 unknown, v=206 -> occ.
  EXPECT_EQ(g.at(0, 1), 0);
  EXPECT_EQ(g.at(1, 1), -1);
  EXPECT_EQ(g.at(2, 1), -1);
  EXPECT_EQ(g.at(0, 0), 100);
  EXPECT_EQ(g.at(1, 0), 100);
  EXPECT_EQ(g.at(2, 0), 100);
}

TEST_F(MapLoaderTest, ScaleAndRawModes) {
  writePgm("m.pgm", {{0, 128, 255}});
  const OccupancyGrid s = rl2::loadMap(write("s.yaml", yaml("m.pgm", "mode: scale\n")));
  EXPECT_EQ(s.at(0, 0), 100);
  const double p = (255.0 - 128.0) / 255.0;
  EXPECT_EQ(s.at(1, 0), static_cast<int8_t>(1 + 98 * (p - 0.196) / (0.65 - 0.196)));
  EXPECT_EQ(s.at(2, 0), 0);

  writePgm("r.pgm", {{0, 42, 100, 255}});
  const OccupancyGrid r = rl2::loadMap(write("r.yaml", yaml("r.pgm", "mode: raw\n")));
  EXPECT_EQ(r.at(0, 0), 0);
  EXPECT_EQ(r.at(1, 0), 42);
  EXPECT_EQ(r.at(2, 0), 100);
  EXPECT_EQ(r.at(3, 0), -1);

  writePgm("bad.pgm", {{0, 150}});
  expectError(write("b.yaml", yaml("bad.pgm", "mode: raw\n")), "bad.pgm", "outside 0..100");
}

TEST_F(MapLoaderTest, ColourPngAveragesChannels) {
  cv::Mat img(1, 2, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = cv::Vec3b(0, 0, 30);      // avg 10 -> occupied
  img.at<cv::Vec3b>(0, 1) = cv::Vec3b(255, 240, 255);  // avg 250 -> free
  cv::imwrite((dir_ / "c.png").string(), img);
  const OccupancyGrid g = rl2::loadMap(write("c.yaml", yaml("c.png")));
  EXPECT_EQ(g.at(0, 0), 100);
  EXPECT_EQ(g.at(1, 0), 0);
}

TEST_F(MapLoaderTest, AbsoluteImagePath) {
  const std::string img = writePgm("abs.pgm", kRows);
  fs::create_directories(dir_ / "sub");
  const OccupancyGrid g = rl2::loadMap(write("sub/m.yaml", yaml(img)));
  EXPECT_EQ(g.width(), 3);
}

TEST_F(MapLoaderTest, BadInputGivesClearErrors) {
  writePgm("m.pgm", kRows);
  expectError((dir_ / "nope.yaml").string(), "nope.yaml", "no such file");
  expectError(dir_.string(), dir_.string(), "directory");
  expectError(write("malformed.yaml", "image: [unclosed\nresolution: 0.05\n"), "malformed.yaml",
              "malformed YAML");
  expectError(write("list.yaml", "- 1\n- 2\n"), "list.yaml", "mapping");
  expectError(write("empty.yaml", ""), "empty.yaml", "mapping");
  for (const std::string key : {"image", "resolution", "origin", "negate", "occupied_thresh",
                                "free_thresh"}) {
    std::string text = yaml("m.pgm");
    const size_t at = text.find(key + ":");
    const size_t end = text.find('\n', at);
    text.erase(at, end - at + 1);
    expectError(write("no_" + key + ".yaml", text), "no_" + key + ".yaml", "missing key '" + key + "'");
  }
  expectError(write("zero_res.yaml", yaml("m.pgm", "", "0", "0")), "zero_res.yaml",
              "resolution must be positive");
  expectError(write("neg_res.yaml", yaml("m.pgm", "", "0", "-0.05")), "neg_res.yaml",
              "resolution must be positive");
  expectError(write("text_res.yaml", yaml("m.pgm", "", "0", "fine")), "text_res.yaml",
              "'resolution' must be a number");
  expectError(write("negate.yaml", yaml("m.pgm", "", "maybe")), "negate.yaml", "'negate'");
  expectError(write("mode.yaml", yaml("m.pgm", "mode: fuzzy\n")), "mode.yaml", "unknown map mode");
  expectError(write("origin.yaml",
                    "image: m.pgm\nresolution: 0.05\norigin: [1, 2]\nnegate: 0\n"
                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n"),
              "origin.yaml", "[x, y, yaw]");
  expectError(write("neg_occ.yaml",
                    "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                    "occupied_thresh: -0.65\nfree_thresh: 0.196\n"),
              "neg_occ.yaml", "occupied_thresh must be in [0, 1]");
  expectError(write("neg_free.yaml",
                    "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                    "occupied_thresh: 0.65\nfree_thresh: -0.1\n"),
              "neg_free.yaml", "free_thresh must be in [0, 1]");
  expectError(write("swapped.yaml",
                    "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                    "occupied_thresh: 0.1\nfree_thresh: 0.5\n"),
              "swapped.yaml", "must not exceed occupied_thresh");
}

TEST_F(MapLoaderTest, BadImagesGiveClearErrors) {
  expectError(write("missing.yaml", yaml("ghost.pgm")), "ghost.pgm", "does not exist");
  write("garbage.pgm", "this is not an image at all");
  expectError(write("garbage.yaml", yaml("garbage.pgm")), "garbage.pgm", "cannot be read or decoded");
  write("truncated.pgm", "P5\n100 100\n255\nabc");
  expectError(write("truncated.yaml", yaml("truncated.pgm")), "truncated.pgm", "cannot");
  cv::Mat deep(2, 2, CV_16UC1, cv::Scalar(1000));
  cv::imwrite((dir_ / "deep.png").string(), deep);
  expectError(write("deep.yaml", yaml("deep.png")), "deep.png", "8 bits per channel");
  fs::create_directories(dir_ / "adir.pgm");
  expectError(write("adir.yaml", yaml("adir.pgm")), "adir.pgm", "not a regular file");
}
