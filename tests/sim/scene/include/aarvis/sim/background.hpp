#pragma once
// Far backgrounds behind the drogue, generated once per scenario from the
// seed: a panorama larger than the frame by a margin on each side, shifted
// by the camera's yaw and pitch (roll is not modelled) so the background
// moves with the receiver's attitude.
//   Sky     vertical gradient with low-contrast cloud texture
//   Tanker  cluttered tanker underside (skin panels, rivet lines, hatches,
//           engine nacelles, the refuelling pod) over the sky
//   Hangar  cluttered laboratory like the paper's robot cell (racks,
//           cabinets, lights, pipes, floor)
//   Flat    uniform grey 100 (measurements and tests)
// Any kind can be toned brighter or darker than the drogue's canopy (a
// bright overcast or a dark sky): SkyTone maps the panorama's grey levels
// v (0..255) to
//   Normal  v
//   Bright  255 - 0.5 (255 - v)   sky 150..205 -> 202..230, flat 100 -> 178
//   Dark    8 + 0.45 v            sky 150..205 -> 76..100, flat 100 -> 53
#include <cstdint>
#include <string>
#include <vector>

#include "aarvis/imaging/image.hpp"

namespace aarvis::sim {

enum class BackgroundKind : std::uint8_t { Sky, Tanker, Hangar, Flat };
enum class SkyTone : std::uint8_t { Normal, Bright, Dark };

const char* to_string(BackgroundKind k) noexcept;
// Parses "sky", "tanker", "hangar", "flat"; throws std::invalid_argument otherwise.
BackgroundKind parse_background(const std::string& name);
const char* to_string(SkyTone t) noexcept;
// Parses "normal", "bright", "dark"; throws std::invalid_argument otherwise.
SkyTone parse_sky(const std::string& name);

class Background {
 public:
  Background(BackgroundKind kind, int width, int height, std::uint64_t seed,
             SkyTone tone = SkyTone::Normal);

  // Copies the frame-sized window shifted by (dx, dy) px (clamped to the
  // margin) into out, which must be width x height.
  void render(imaging::ImageU8 out, double dx_px, double dy_px) const;

  BackgroundKind kind() const noexcept { return kind_; }
  int margin() const noexcept { return margin_; }
  imaging::ConstImageU8 panorama() const noexcept {
    return imaging::ConstImageU8(pixels_.data(), pano_w_, pano_h_);
  }

 private:
  BackgroundKind kind_;
  int width_;
  int height_;
  int margin_;
  int pano_w_;
  int pano_h_;
  std::vector<std::uint8_t> pixels_;
};

}  // namespace aarvis::sim
