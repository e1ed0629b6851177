// Tests of the learning-rate schedule and the step budget of the trainer
// (core/model/trainer.h), which the training defaults use.
#include <catch2/catch.hpp>

#include "core/base/error.h"
#include "core/model/trainer.h"
#include "tests/core/trainer_fixtures.h"

using namespace saae;

TEST_CASE("the cosine schedule warms up, peaks and decays to its floor", "[trainer][schedule]") {
  const float lr = 3e-3f;
  const long total = 1001;  // steps 0..1000
  auto at = [&](long step) { return scheduled_lr(LrSchedule::cosine, lr, step, total, 0.1f, 0.05f); };
  CHECK(at(0) == Approx(lr / 10));
  CHECK(at(50) == Approx(lr * (0.1 + 0.9 * 0.5)));  // half way through the warm-up
  CHECK(at(100) == Approx(lr));                     // the peak, where the warm-up ends
  CHECK(at(550) == Approx(lr * (0.05 + 0.95 * 0.5)));  // half way down the cosine
  CHECK(at(1000) == Approx(lr * 0.05));
  for (long s = 101; s <= 1000; ++s) CHECK(at(s) <= at(s - 1));
  CHECK(scheduled_lr(LrSchedule::constant, lr, 500, total, 0.1f, 0.05f) == lr);
  CHECK(parse_lr_schedule("cosine") == LrSchedule::cosine);
  CHECK_THROWS_WITH(parse_lr_schedule("step"), Catch::Contains("known: constant, cosine"));
}

TEST_CASE("min_steps gives a small dataset as many epochs as it needs", "[trainer][schedule]") {
  test::TinySetup s = test::tiny_setup(ModelKind::saae, 40);  // 40 windows, B = 8: 5 steps an epoch
  TrainerOptions o = test::tiny_options(2);
  o.min_steps = 23;
  o.lr_schedule = LrSchedule::cosine;
  Trainer t(s.model, s.train, s.val, o);
  CHECK(t.latest()->epochs_total == 5);  // ceil(23 / 5)
  t.start();
  t.join();
  const auto snap = t.latest();
  CHECK(snap->state == TrainerState::finished);
  CHECK(snap->step == 25);
  CHECK(snap->epoch == 5);
  // The last step ran at the schedule's floor.
  CHECK(snap->lr == Approx(o.lr * o.lr_floor).epsilon(1e-3));
  // Without min_steps the epochs alone count.
  TrainerOptions plain = test::tiny_options(2);
  Trainer u(s.model, s.train, s.val, plain);
  u.start();
  u.join();
  CHECK(u.latest()->step == 10);
  CHECK(u.latest()->lr == plain.lr);
}

TEST_CASE("a run longer than lr_full_steps peaks at lr x sqrt(full / steps)", "[trainer][lr]") {
  CHECK(budget_lr(5e-3f, 640, 640) == 5e-3f);
  CHECK(budget_lr(5e-3f, 640, 100) == 5e-3f);
  CHECK(budget_lr(5e-3f, 640, 2560) == Approx(2.5e-3f));
  CHECK(budget_lr(5e-3f, 640, 5550) == Approx(1.698e-3f).epsilon(1e-3));
  CHECK(budget_lr(5e-3f, 0, 5550) == 5e-3f);  // 0: lr as given
  // The trainer applies it: 40 windows of batch 8 are 5 steps an epoch, 8
  // epochs 40 steps, so a full length of 10 steps halves the peak.
  test::TinySetup s = test::tiny_setup(ModelKind::saae, 40);
  TrainerOptions o = test::tiny_options(8);
  o.lr = 4e-3f;
  o.lr_full_steps = 10;
  Trainer t(s.model, s.train, s.val, o);
  CHECK(t.latest()->lr == Approx(2e-3f));
  t.start();
  t.join();
  CHECK(t.latest()->step == 40);
  CHECK(t.latest()->lr == Approx(2e-3f));  // the constant schedule stays at the scaled peak
}

TEST_CASE("the adversarial learning-rate ratio warms up linearly, then holds", "[trainer][lr]") {
  CHECK(adversarial_ratio_at(0.1f, 0.5f, 4000, 0) == Approx(0.1f));
  CHECK(adversarial_ratio_at(0.1f, 0.5f, 4000, 1000) == Approx(0.2f));
  CHECK(adversarial_ratio_at(0.1f, 0.5f, 4000, 3000) == Approx(0.4f));
  CHECK(adversarial_ratio_at(0.1f, 0.5f, 4000, 4000) == Approx(0.5f));
  CHECK(adversarial_ratio_at(0.1f, 0.5f, 4000, 90000) == Approx(0.5f));
  // No ramp: the ratio from the first step, as the reference model has it.
  CHECK(adversarial_ratio_at(0.1f, 0.5f, 0, 0) == Approx(0.5f));
  // The training defaults start at the reference's ratio.
  CHECK(kTrainingDefaults.adversarial_lr_start == Approx(0.1f));
  CHECK(kTrainingDefaults.adversarial_lr_ratio > kTrainingDefaults.adversarial_lr_start);
}

TEST_CASE("a run that its epochs set ends the adversarial ramp by ramp_epochs, and one lengthened to min_steps "
          "keeps the ramp's steps", "[trainer][lr]") {
  // Bandai dataset-1: 36 steps an epoch, 50 epochs: 18 epochs are 648 steps.
  CHECK(adversarial_ramp_length(2000, 18, 50, 50, 36) == 648);
  // dataset-2: 111 steps an epoch; 18 epochs are 1,998 steps.
  CHECK(adversarial_ramp_length(2000, 18, 50, 50, 111) == 1998);
  // A larger corpus: 18 epochs are longer than the ramp, which stays.
  CHECK(adversarial_ramp_length(2000, 18, 50, 50, 300) == 2000);
  // The demo: 10 steps an epoch, lengthened from 50 to 64 epochs by min_steps.
  CHECK(adversarial_ramp_length(2000, 18, 50, 64, 10) == 2000);
  // No epoch rule, or a constant ratio.
  CHECK(adversarial_ramp_length(2000, 0, 50, 50, 36) == 2000);
  CHECK(adversarial_ramp_length(0, 18, 50, 50, 36) == 0);
  CHECK(kTrainingDefaults.adversarial_ramp_epochs == 18);

  // The trainer uses it and reports it: 40 windows of batch 8 are 5 steps an
  // epoch, so 2 ramp epochs are 10 steps of an 8-epoch run.
  test::TinySetup s = test::tiny_setup(ModelKind::saae, 40);
  TrainerOptions o = test::tiny_options(8);
  o.adversarial_lr_start = 0.1f;
  o.adversarial_lr_ratio = 0.5f;
  o.adversarial_ramp_steps = 1000;
  o.adversarial_ramp_epochs = 2;
  Trainer t(s.model, s.train, s.val, o);
  CHECK(t.latest()->adversarial_ramp_steps == 10);
  t.start();
  t.join();
  CHECK(t.latest()->adversarial_ramp_steps == 10);
  // Lengthened by min_steps, the same run keeps the 1,000 steps.
  o.min_steps = 60;
  Trainer u(s.model, s.train, s.val, o);
  CHECK(u.latest()->adversarial_ramp_steps == 1000);
}

TEST_CASE(
    "a corpus too small for the default epochs' steps trains a narrower network for more steps, "
    "with the velocity and amplitude terms",
    "[trainer]") {
  // 50 epochs of 12 batches of 32 are 600 steps, under the 640 of the
  // budget; 13 batches are 650.
  CHECK(saae::small_corpus(384));
  CHECK_FALSE(saae::small_corpus(385));
  CHECK(saae::small_corpus_max_windows() == 384);
  const saae::DefaultRun small = saae::default_run(338, 256), large = saae::default_run(3552, 256);
  CHECK(small.hidden == 128);
  CHECK(small.min_steps == 1920);
  CHECK(small.lr_full_steps == 1920);
  CHECK(small.velocity_loss == 1.0f);
  CHECK(small.amplitude_loss == 1.0f);
  CHECK(large.hidden == 256);
  CHECK(large.velocity_loss == 0.0f);
  CHECK(large.amplitude_loss == 0.0f);
  CHECK(large.min_steps == saae::kTrainingDefaults.min_steps);
  CHECK(large.lr_full_steps == saae::kTrainingDefaults.lr_full_steps);
}
