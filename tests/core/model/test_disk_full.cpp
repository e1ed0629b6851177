// A disk that fills up under the trainer: the periodic and final saves fail
// with the system's reason, training goes on, the previous model file stays
// as it was and no temporary file is left behind. The full disk is a real
// one: a 1 MiB tmpfs mounted for the test (root only; skipped otherwise).
#include <catch2/catch.hpp>

#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/model/model_file.h"
#include "core/model/trainer.h"
#include "tests/test_paths.h"
#include "tests/core/trainer_fixtures.h"

namespace {

namespace fs = std::filesystem;

// Unmounts on every way out of the test.
struct TinyDisk {
  fs::path dir;
  bool mounted = false;
  explicit TinyDisk(const fs::path& where) : dir(where) {
    mounted = ::geteuid() == 0 && ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=1m") == 0;
  }
  ~TinyDisk() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
  }
};

}  // namespace

TEST_CASE("trainer saves on a full disk fail cleanly and leave the previous model intact", "[trainer][faults]") {
  // A run that crashed leaves its tmpfs mounted, and the scratch folder could
  // not be emptied: detach any such leftover first (errors mean there is none).
  ::umount2((fs::path(SAAE_BINARY_DIR) / "test-scratch" / "trainer_disk_full" / "disk").c_str(), MNT_DETACH);
  const auto scratch = saae::test::scratch_dir("trainer_disk_full");
  const fs::path mnt = scratch / "disk";
  fs::create_directories(mnt);
  TinyDisk disk(mnt);
  if (!disk.mounted) SAAE_SKIP("cannot mount a tmpfs here (needs root): " << std::strerror(errno));

  const saae::ModelConfig cfg = saae::model_preset("tiny", saae::ModelKind::csaae, 12, 3, 2);
  const saae::WindowSet train = saae::test::synthetic_windows(24, cfg.T, 12, 3, 2, 0),
                        val = saae::test::synthetic_windows(6, cfg.T, 12, 3, 2, 1);
  saae::TrainerOptions o = saae::test::tiny_options(1);
  o.save_path = (mnt / "model.safetensors").string();
  {
    saae::Trainer first(saae::make_model(cfg, 5), train, val, o);
    first.start();
    first.join();
    REQUIRE(first.latest()->saved);
  }
  const std::string previous = saae::read_file(o.save_path);

  // Fill the disk to the last byte.
  {
    FILE* f = std::fopen((mnt / "filler").c_str(), "wb");
    REQUIRE(f);
    const std::string block(4096, 'x');
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size() && std::fflush(f) == 0) {
    }
    std::fclose(f);
  }
  o.epochs = 2;
  o.save_every = 1;
  saae::Trainer second(saae::make_model(cfg, 6), train, val, o);
  second.start();
  second.join();
  const auto snap = second.latest();
  CHECK(snap->state == saae::TrainerState::finished);
  CHECK(snap->epoch == 2);          // training went on
  CHECK(snap->save_failures == 2);  // epoch 1 and the final save
  CHECK(!snap->saved);
  CHECK_THAT(snap->message, Catch::Contains(o.save_path) && Catch::Contains("No space left on device"));
  CHECK(saae::read_file(o.save_path) == previous);
  CHECK_NOTHROW(saae::load_model_file(o.save_path));
  // Only the model and the filler: the failed saves removed their temporaries.
  int files = 0;
  for (const auto& e : fs::directory_iterator(mnt)) {
    INFO(e.path().string());
    CHECK((e.path().filename() == "model.safetensors" || e.path().filename() == "filler"));
    ++files;
  }
  CHECK(files == 2);
}
