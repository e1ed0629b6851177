#include "app/cli/commands.h"

#include <array>
#include <cstdio>

namespace saae::app {

#if !SAAE_HAVE_RENDER
// Built with SAAE_BUILD_STUDIO=OFF: the commands that draw exist (so --help
// lists them) but explain why they cannot run.
int cmd_render(int, char**) {
  std::fprintf(stderr, "saae render: this saae was built without the renderer (SAAE_BUILD_STUDIO=OFF)\n");
  return 1;
}
int cmd_bench_render(int, char**) {
  std::fprintf(stderr, "saae bench render: this saae was built without the renderer (SAAE_BUILD_STUDIO=OFF)\n");
  return 1;
}
int cmd_bench_character(int, char**) {
  std::fprintf(stderr, "saae bench character: this saae was built without the renderer (SAAE_BUILD_STUDIO=OFF)\n");
  return 1;
}
#endif

// Function-local constant tables: no registration through static
// initialisers, so the order here is the order `saae --help` lists.
std::span<const Command> commands() {
  static constexpr Command table[] = {
      {"info", "Describe a BVH or glTF file (joints, frames, rate; --json)", cmd_info},
      {"convert", "Convert BVH <-> glTF (.glb/.gltf) or BVH to the conventional layout (--fps)",
       cmd_convert},
      {"retarget", "Put a clip or a folder of clips on another skeleton or character (BVH, glTF; --to TARGET)",
       cmd_retarget},
      {"dataset", "Describe a dataset folder or the demo corpus (clips, labels, table; --json)",
       cmd_dataset},
      {"demo-corpus", "Write the built-in demo corpus as BVH + labels.csv", cmd_demo_corpus},
      {"render", "Render a BVH frame or a contact sheet of the clip to PNG (headless)", cmd_render},
      {"train", "Train a model on a dataset folder or the demo corpus (--out MODEL.safetensors)",
       cmd_train},
      {"export-windows",
       "Write a dataset's training windows for pytorch/train.py (-o WINDOWS.safetensors)",
       cmd_export_windows},
      {"generate", "Generate a BVH clip for an activity and emotion from a model", cmd_generate},
      {"restyle", "Restyle a BVH clip to another emotion or activity with a model", cmd_restyle},
      {"encode", "Print the latent codes of a BVH clip (one per window; --json)", cmd_encode},
      {"label-latents",
       "Fit a csaae's label latents to its training windows and save them in the model",
       cmd_label_latents},
      {"detail",
       "Fit the fast detail a model's decoder leaves out (tremor, shake) and save it in the model",
       cmd_detail},
      {"eval", "Evaluate models: Parzen log-likelihood, accuracy, FID, diversity, restyle, skating",
       cmd_eval},
      {"eval-clips",
       "The long-clip check: each label pair's 30 s clip and loop against the real clips",
       cmd_eval_clips},
      {"eval-path",
       "The path check: clips along a line, a curve and corners against the path and the real "
       "clips' pace",
       cmd_eval_path},
      {"experiment",
       "Reproduce the SAAE paper's comparison (experiment paper --data DIR --out DIR)",
       cmd_experiment},
      {"bench", "Benchmarks (saae bench --help lists them)", cmd_bench},
  };
  return table;
}

std::span<const Command> benchmarks() {
  static constexpr Command table[] = {
      {"io", "BVH parse speed over a folder (--data DIR)", cmd_bench_io},
      {"gltf", "glTF export and import speed, in memory (--data DIR or a synthetic clip)", cmd_bench_gltf},
      {"dataset", "Dataset load time and peak memory (--data DIR|demo)", cmd_bench_dataset},
      {"train", "SAAE training step speed, optionally against the PyTorch peer (--peer)", cmd_bench_train},
      {"decode", "SAAE decoding speed for one clip and a batch (--peer)", cmd_bench_decode},
      {"clip", "The clip plan the studio plays and exports (10 s, a sequence) against one decoder run", cmd_bench_clip},
      {"render", "Renderer ms per frame, headless (demo walk or IN.bvh; --size 512x512 --frames N)", cmd_bench_render},
      {"character", "The studio viewport's p95 frame time with a skinned character playing (CHARACTER.glb)",
       cmd_bench_character},
      {"parzen", "Parzen log-likelihood, 10,000 x 10,000 windows of 64 x 136", cmd_bench_parzen},
      {"retarget", "Retargeting a 10 s clip onto a character, with and without the feet planted (--to FILE)",
       cmd_bench_retarget},
  };
  return table;
}

}  // namespace saae::app
