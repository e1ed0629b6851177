// render/contact_sheet.h: a whole clip in one image. N frames spread evenly
// over the clip, each rendered into a tile (camera framed on that frame at
// the clip's fixed distance, so poses compare at the same scale) and labelled
// with its frame number, tiled left to right, top to bottom, each row with an
// optional caption.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/image.h"
#include "render/motion_scene.h"
#include "render/renderer.h"

namespace saae {

struct SheetOptions {
  int frames = 8;            // how many tiles
  int tile_width = 256, tile_height = 256;
  int columns = 0;           // 0: about square (ceil(sqrt(frames)))
  bool trails = false;
  bool auto_frame = true;    // frame each tile; false: use `camera` as given
  // Drawn along the bottom of every row of tiles (the paper's Fig. 2 names
  // each row's clip so): one line each, in its colour (default light grey).
  std::vector<std::string> caption;
  std::vector<std::uint32_t> caption_colours;
};

// `camera` supplies yaw, pitch and fov (and everything when !auto_frame).
Image render_contact_sheet(Renderer& renderer, std::span<const Actor> actors, const Stage& stage,
                           const Camera& camera, const SheetOptions& options);

}  // namespace saae
