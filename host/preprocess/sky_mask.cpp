// Sky mask of Algorithm 1. The paper leaves the colour ranges and the "lower part" open; our
// choices are in SkyConfig. A colour rule alone calls every bright grey or pale blue surface sky
// (a white wall, a van, the white paper of an indoor scene), so a pixel must also pass what sets
// the sky apart from a surface:
// - no texture in either band: the sky has no detail at the mask's scale, a wall has plaster,
//   print, stains and edges. The NIR view's texture (a surface nearer than the sky shows other
//   detail there at the same coordinates) is returned for removeMatchedSky to judge per
//   superpixel: a pixel of sky beside a near object sees that object in the NIR view (it is
//   occluded there), so a per-pixel NIR test would eat a band of sky beside every post;
// - a clear (bluish) sky is dark in the NIR: Rayleigh scattering falls with the fourth power of
//   the wavelength, while paint and pigments reflect the NIR at least as well as the blue;
// - it is connected to the top of the view the scene fills: flooded from the first rows below a
//   gray card, given (first_row) or found in the image (a uniform dark band across the top).
// The matcher's own evidence (a surface matches at a disparity, the sky at infinity) is applied
// after the pre-matching: removeMatchedSky.
#include <opencv2/imgproc.hpp>

#include "msstereo/preprocess.hpp"

namespace msstereo {
namespace {

// Texture of a small 8-bit image: the 3x3 morphological gradient (max - min), its 5x5 median.
// The median keeps one stray edge or a noisy pixel from marking the sky around it as textured,
// and does not spread a skyline's edge into the sky as a mean would.
cv::Mat textureOf(const cv::Mat& small_gray) {
  cv::Mat grad, tex;
  cv::morphologyEx(small_gray, grad, cv::MORPH_GRADIENT, cv::Mat());
  cv::medianBlur(grad, tex, 5);
  return tex;
}

// The texture of a pixel's own side of a boundary: the least texture (3x3 median of the 3x3 max -
// min) of the four 3x3 windows that have the pixel as a corner. A sky pixel beside a trunk, the
// skyline or in a corner between them has one such window in the sky, where the centred window
// holds the object's pixels (measured: half the sky within 3-6 px of an edge, a tenth within 6-12
// px, was lost this way). An object's boundary pixel keeps its texture: each of its windows holds
// the object and the edge.
cv::Mat ownSideTexture(const cv::Mat& small_gray) {
  cv::Mat grad, med;
  cv::morphologyEx(small_gray, grad, cv::MORPH_GRADIENT, cv::Mat());
  cv::medianBlur(grad, med, 3);
  // The windows with the pixel as a corner are centred on its diagonal neighbours.
  const cv::Mat corners = (cv::Mat_<std::uint8_t>(3, 3) << 1, 0, 1, 0, 0, 0, 1, 0, 1);
  cv::Mat out;
  cv::erode(med, out, corners);
  return out;
}

// Rows of the small image covered by a uniform band across the top (the rig's gray card): every
// pixel without texture (at most texture_max, the sky's own bound) and none a sky candidate (an 18
// % card is far darker than the sky). A band that leaves nothing below it is not a card.
int uniformTopRows(const cv::Mat& texture, const cv::Mat& candidate, int texture_max,
                   int last_row) {
  int rows = 0;
  for (; rows < last_row; ++rows) {
    const std::uint8_t* t = texture.ptr<std::uint8_t>(rows);
    const std::uint8_t* c = candidate.ptr<std::uint8_t>(rows);
    bool uniform = true;
    for (int x = 0; x < texture.cols && uniform; ++x) uniform = t[x] <= texture_max && !c[x];
    if (!uniform) break;
  }
  return rows < last_row ? rows : 0;
}

}  // namespace

cv::Mat computeSkyMask(const cv::Mat& rgb8, const SkyConfig& config, int first_row) {
  return computeSkyMask(rgb8, cv::Mat(), config, first_row);
}

cv::Mat computeSkyMask(const cv::Mat& rgb8, const cv::Mat& nir8, const SkyConfig& config,
                       int first_row, cv::Mat* nir_textured) {
  CV_Assert(rgb8.type() == CV_8UC3);
  CV_Assert(nir8.empty() || (nir8.type() == CV_8UC1 && nir8.size() == rgb8.size()));
  cv::Mat mask_full = cv::Mat::zeros(rgb8.size(), CV_8UC1);
  if (nir_textured) *nir_textured = cv::Mat::zeros(rgb8.size(), CV_8UC1);
  if (!config.enabled) return mask_full;

  const int factor = std::max(1, config.downscale);
  const cv::Size small_size(std::max(1, rgb8.cols / factor), std::max(1, rgb8.rows / factor));
  cv::Mat small, small_gray, small_nir;
  cv::resize(rgb8, small, small_size, 0, 0, cv::INTER_AREA);
  cv::cvtColor(small, small_gray, cv::COLOR_BGR2GRAY);
  const cv::Mat tex_rgb = textureOf(small_gray);
  cv::Mat tex_nir;
  if (!nir8.empty()) {
    cv::resize(nir8, small_nir, small_size, 0, 0, cv::INTER_AREA);
    tex_nir = textureOf(small_nir);
  }
  if (config.blur_sigma > 0) {
    cv::GaussianBlur(small, small, cv::Size(0, 0), config.blur_sigma);
    if (!small_nir.empty())
      cv::GaussianBlur(small_nir, small_nir, cv::Size(0, 0), config.blur_sigma);
  }
  cv::Mat hsv;
  cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);

  // Sky colour (the paper's HSV rule) over the whole small image: the card search needs to know
  // where it is, too.
  cv::Mat colour = cv::Mat::zeros(small.size(), CV_8UC1);
  for (int y = 0; y < small.rows; ++y) {
    const cv::Vec3b* row = hsv.ptr<cv::Vec3b>(y);
    std::uint8_t* out = colour.ptr<std::uint8_t>(y);
    for (int x = 0; x < small.cols; ++x) {
      const int h = row[x][0], s = row[x][1], v = row[x][2];
      if (v < config.value_min) continue;
      const bool bluish =
          h >= config.blue_hue_min && h <= config.blue_hue_max && s <= config.blue_saturation_max;
      const bool greyish = s <= config.grey_saturation_max;
      if (greyish) {
        out[x] = 255;
      } else if (bluish) {
        out[x] = 128;  // bluish: the NIR test below applies
      }
    }
  }

  const int last_row = std::min(small.rows, static_cast<int>(small.rows * config.never_sky_below));
  first_row = std::max(0, std::min(first_row, rgb8.rows));
  int seed_row = std::min(small.rows, (first_row + factor - 1) / factor);
  if (config.find_gray_card && config.texture_max > 0) {
    // The first small row below the card may mix card and scene: the flood seeds from three rows
    // and the full-resolution edge test carves the card's edge, so it may stay a candidate (it
    // was cut before, which cost a full row of sky below the card: 1.4 points of sky IoU on
    // solar-panel).
    const int card = uniformTopRows(tex_rgb, colour, config.texture_max, last_row);
    if (card > 0) {
      seed_row = std::max(seed_row, card);
      first_row = std::max(first_row, std::min(rgb8.rows, card * factor));
    }
  }

  // The card search above keeps the plain texture: the card's own lower edge must stop it.
  const cv::Mat tex_sky = ownSideTexture(small_gray);
  cv::Mat sky = cv::Mat::zeros(small.size(), CV_8UC1);
  for (int y = seed_row; y < last_row; ++y) {
    const std::uint8_t* c = colour.ptr<std::uint8_t>(y);
    const cv::Vec3b* bgr = small.ptr<cv::Vec3b>(y);
    const std::uint8_t* tr = tex_sky.ptr<std::uint8_t>(y);
    const std::uint8_t* n = small_nir.empty() ? nullptr : small_nir.ptr<std::uint8_t>(y);
    std::uint8_t* out = sky.ptr<std::uint8_t>(y);
    for (int x = 0; x < small.cols; ++x) {
      if (!c[x]) continue;
      if (config.texture_max > 0 && tr[x] > config.texture_max) continue;
      if (c[x] == 128 && n && n[x] > config.blue_nir_ratio_max * bgr[x][0]) continue;
      out[x] = 255;
    }
  }

  if (config.connected_to_top && seed_row < last_row) {
    // Flood from the sky pixels of the first rows that see the scene (a few, since the texture
    // of the card's lower edge reaches a small pixel or two into the sky); whatever is not
    // reached is dropped.
    constexpr int kSeedRows = 3;
    cv::Mat reached = cv::Mat::zeros(sky.rows + 2, sky.cols + 2, CV_8UC1);
    for (int y = seed_row; y < std::min(last_row, seed_row + kSeedRows); ++y)
      for (int x = 0; x < sky.cols; ++x) {
        if (sky.at<std::uint8_t>(y, x) && !reached.at<std::uint8_t>(y + 1, x + 1)) {
          cv::floodFill(sky, reached, cv::Point(x, y), 255, nullptr, 0, 0,
                        4 | cv::FLOODFILL_MASK_ONLY | (1 << 8));
        }
      }
    sky = reached(cv::Rect(1, 1, sky.cols, sky.rows)).clone();
    sky.setTo(255, sky);
  }

  cv::resize(sky, mask_full, rgb8.size(), 0, 0, cv::INTER_NEAREST);
  if (nir_textured && !tex_nir.empty() && config.texture_max > 0)
    cv::resize(tex_nir > config.texture_max, *nir_textured, rgb8.size(), 0, 0, cv::INTER_NEAREST);
  // Re-apply the lower limit at full resolution so rounding of the small image cannot leak.
  const int full_last = static_cast<int>(rgb8.rows * config.never_sky_below);
  if (full_last < rgb8.rows) mask_full.rowRange(std::max(0, full_last), rgb8.rows).setTo(0);
  mask_full.rowRange(0, first_row).setTo(0);  // the card, not the sky
  if (config.edge_max > 0) {
    // The mask is found at 1/downscale, where a rod or a thin post against the sky vanishes into
    // it. Sky has no sharp edges: pixels within two pixels of a full-resolution edge are not sky,
    // which carves such obstacles back out.
    cv::Mat gray, grad;
    cv::cvtColor(rgb8, gray, cv::COLOR_BGR2GRAY);
    cv::morphologyEx(gray, grad, cv::MORPH_GRADIENT, cv::Mat());
    cv::Mat edges = grad > config.edge_max;
    cv::dilate(edges, edges, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
    mask_full.setTo(0, edges);
  }
  return mask_full;
}

}  // namespace msstereo
