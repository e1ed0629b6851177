// app/studio/studio_main.cpp: entry point of saae-studio. Parses the options and
// hands over to App; everything else lives in app/studio_app.cpp.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <regex>

#include "app/studio/studio_app.h"

int main(int argc, char** argv) {
  saae::app::StudioOptions o;
  CLI::App cli{"saae-studio: train, explore and export motion with sequential adversarial autoencoders"};
  std::string size = "1280x800";
  cli.add_option("--data", o.data, "Dataset folder of labelled BVH clips, or 'demo' for the built-in corpus");
  cli.add_option("--model", o.model, "Model file (.safetensors) to load at start");
  cli.add_flag("--train", o.train, "Start training at once");
  cli.add_option("--frames", o.frames, "Run N frames, then exit (for tests and measurements)")->check(CLI::NonNegativeNumber);
  cli.add_option("--screenshot", o.screenshot, "Save the last frame as a PNG");
  cli.add_option("--stats", o.stats, "Write frame-time statistics as JSON");
  cli.add_option("--size", size, "Window size WxH");
  cli.add_option("--ui-size", o.ui_size,
                 "UI size on top of the monitor's scale, 0.75 to 2 (as View > UI size; kept for "
                 "the next session)")
      ->check(CLI::Range(0.75f, 2.0f));
  cli.add_flag("--headless", o.headless, "No window (needs --frames); screenshots are rendered in software");
  cli.add_option("--config-dir", o.config_dir, "Settings folder (default $XDG_CONFIG_HOME/saae-studio)");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e) == 0 ? 0 : 2;
  }
  std::smatch m;
  if (!std::regex_match(size, m, std::regex("([0-9]{2,5})x([0-9]{2,5})"))) {
    std::fprintf(stderr, "saae-studio: --size must be WxH, e.g. 1280x800 (got '%s')\n", size.c_str());
    return 2;
  }
  o.width = std::stoi(m[1]);
  o.height = std::stoi(m[2]);
  if (o.headless && o.frames == 0) {
    std::fprintf(stderr, "saae-studio: --headless needs --frames N\n");
    return 2;
  }
  try {
    saae::app::App app(o);
    return app.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saae-studio: %s\n", e.what());
    return 1;
  }
}
