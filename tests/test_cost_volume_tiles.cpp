// costVolumeTiles, the split of a cost volume into tiles of whole rows that both device backends
// use for the pre-matching and the parabola inputs: the tiles cover every row once, in order,
// each within the tile size and as large as it allows, and a row that no buffer can hold is an
// InputError. (BackendParityKernels.FullSizeVolumeInTiles runs the kernels over such tiles.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>

#include "backends/backend_internal.hpp"
#include "msstereo/types.hpp"

namespace {

using msstereo::CostVolume;
using msstereo::backends::CostTile;
using msstereo::backends::costVolumeTiles;

CostVolume shape(int width, int height, int disparities) {
  CostVolume v;
  v.width = width;
  v.height = height;
  v.disparities = disparities;
  return v;  // the tiles depend on the shape only: no storage needed
}

// Every row in exactly one tile, in order, offsets and sizes in bytes of `cost`, every tile within
// `tile_bytes` (or one row where a row is larger), and no tile that could have taken another row
// unless it is the last.
void expectTiling(const CostVolume& v, std::uint64_t tile_bytes, std::uint64_t limit_bytes) {
  const std::size_t row_bytes = static_cast<std::size_t>(v.width) * v.disparities;
  const std::vector<CostTile> tiles = costVolumeTiles(v, tile_bytes, limit_bytes, "the limit");
  ASSERT_FALSE(tiles.empty());
  int next_row = 0;
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const CostTile& t = tiles[i];
    SCOPED_TRACE("tile " + std::to_string(i));
    EXPECT_EQ(t.first_row, next_row);
    EXPECT_GE(t.rows, 1);
    EXPECT_EQ(t.offset, static_cast<std::size_t>(t.first_row) * row_bytes);
    EXPECT_EQ(t.bytes, static_cast<std::size_t>(t.rows) * row_bytes);
    EXPECT_LE(t.bytes, limit_bytes);
    EXPECT_LE(t.bytes, tiles.front().bytes);  // one buffer of the first tile's size serves all
    if (t.rows > 1) {
      EXPECT_LE(t.bytes, tile_bytes);
    }
    if (i + 1 < tiles.size()) {
      EXPECT_GT(t.bytes + row_bytes, std::min(tile_bytes, limit_bytes));
    }
    next_row += t.rows;
  }
  EXPECT_EQ(next_row, v.height);
}

TEST(BackendCostVolumeTiles, CoverEveryRowOnceWithinTheTileSize) {
  const std::uint64_t mib64 = std::uint64_t{64} << 20;
  expectTiling(shape(1280, 1024, 101), mib64, mib64);  // the benchmark's volume: several tiles
  expectTiling(shape(1280, 1024, 101), std::uint64_t{8} << 30, std::uint64_t{8} << 30);  // one
  expectTiling(shape(631, 479, 65), 631 * 65 * 7 + 5, mib64);  // 7 rows a tile, a short last one
  expectTiling(shape(631, 479, 65), 631 * 65, mib64);          // one row a tile
  expectTiling(shape(1, 1, 1), mib64, mib64);
  expectTiling(shape(17, 3, 2), 17 * 2 * 3, 17 * 2 * 3);  // exactly the whole volume
  // A row larger than the preferred tile but within the limit: one row per tile.
  const std::vector<CostTile> rows = costVolumeTiles(shape(100, 9, 10), 999, 1000, "the limit");
  ASSERT_EQ(rows.size(), 9u);
  for (const CostTile& t : rows) EXPECT_EQ(t.rows, 1);
}

TEST(BackendCostVolumeTiles, EmptyVolumeHasNoTiles) {
  EXPECT_TRUE(costVolumeTiles(shape(0, 0, 5), 1 << 20, 1 << 20, "the limit").empty());
  EXPECT_TRUE(costVolumeTiles(shape(7, 0, 5), 1 << 20, 1 << 20, "the limit").empty());
}

TEST(BackendCostVolumeTiles, RowBeyondTheLimitIsAnInputError) {
  try {
    costVolumeTiles(shape(1000, 4, 300), 1 << 20, 299999, "the device's buffer range");
    FAIL() << "no InputError";
  } catch (const msstereo::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("300000 bytes"), std::string::npos) << what;
    EXPECT_NE(what.find("the device's buffer range"), std::string::npos) << what;
  }
  // A row exactly at the limit fits: one row per tile.
  EXPECT_EQ(costVolumeTiles(shape(1000, 4, 300), 1 << 20, 300000, "the limit").size(), 4u);
}

}  // namespace
