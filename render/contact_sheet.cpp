#include "render/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/base/error.h"

namespace saae {

Image render_contact_sheet(Renderer& renderer, std::span<const Actor> actors, const Stage& stage,
                           const Camera& camera, const SheetOptions& options) {
  if (options.frames <= 0) throw Error("contact sheet: the number of frames must be positive");
  const std::vector<int> frames = spread_frames(stage.frames, options.frames);
  const int columns = options.columns > 0
                          ? options.columns
                          : static_cast<int>(std::ceil(std::sqrt(double(frames.size()))));
  const float aspect = float(options.tile_width) / float(options.tile_height);
  const int scale = options.tile_height >= 200 ? 2 : 1;
  std::vector<Image> tiles;
  for (int f : frames) {
    Camera cam = camera;
    if (options.auto_frame) frame_camera(cam, actors, stage, f, aspect);
    Image tile = renderer.render_image(make_scene(actors, stage, f, options.trails), cam,
                                       options.tile_width, options.tile_height);
    draw_label(tile, 4 * scale, 4 * scale, std::to_string(f), scale, 0xF2F2F2FFu);
    // A one-pixel darker frame separates neighbouring tiles.
    for (int x = 0; x < tile.width; ++x)
      for (int y : {0, tile.height - 1})
        for (int c = 0; c < 3; ++c) tile.pixel(x, y)[c] = static_cast<std::uint8_t>(tile.pixel(x, y)[c] * 0.7);
    for (int y = 0; y < tile.height; ++y)
      for (int x : {0, tile.width - 1})
        for (int c = 0; c < 3; ++c) tile.pixel(x, y)[c] = static_cast<std::uint8_t>(tile.pixel(x, y)[c] * 0.7);
    tiles.push_back(std::move(tile));
  }
  Image sheet = tile_images(tiles, columns, 0x808080FFu);
  if (!options.caption.empty()) {
    // Each row captioned on its own strip, so the band sits under its tiles.
    const int th = options.tile_height, tw = sheet.width;
    for (int y0 = 0; y0 + th <= sheet.height; y0 += th) {
      Image strip(tw, th);
      for (int y = 0; y < th; ++y) std::copy_n(sheet.pixel(0, y0 + y), tw * 4, strip.pixel(0, y));
      draw_caption(strip, options.caption, options.caption_colours);
      for (int y = 0; y < th; ++y) std::copy_n(strip.pixel(0, y), tw * 4, sheet.pixel(0, y0 + y));
    }
  }
  return sheet;
}

}  // namespace saae
