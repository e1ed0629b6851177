// core/data/demo_corpus.h: a procedural labelled mocap corpus, so that the studio
// and the command line work on a fresh machine without any data.
//
// A 21-joint humanoid (Bandai-like names, Y up, Z forward, centimetres, Hips
// as the root) performs 6 activities (walk, run, jump, wave, bow, lift) under
// 6 emotions (neutral, happy, sad, angry, proud, tired), 3 takes each, 4 s at
// 30 fps: 108 clips, about 13,000 frames, generated in a few milliseconds.
//
// The motions are built from joint-angle curves: gait cycles whose hip, knee
// and ankle curves follow the shape of clinical gait data, with the arms
// counter-swinging; a crouch-takeoff-flight-landing jump; a raised waving
// arm; a bow from the hips and spine; a squat-and-lift. The root follows the
// feet: its height keeps the lowest point of the feet on the ground and, for
// walking, it advances by the backward motion of the stance foot, so the feet
// stay planted and the speed follows from stride length and tempo.
//
// Emotions change what the literature on emotional gait and gesture reports
// (Roether et al. 2009, Gross et al. 2012): sad is slow with short strides,
// little arm swing, a flexed spine and the head down; happy is faster and
// bouncy with a big arm swing and the head up; angry is fast, jerky and large;
// proud is upright with the chest out, head up and long strides; tired is
// slow and drooping with dragging feet; neutral is the baseline. Takes differ
// in body proportions, speed, phase, facing and small smooth noise.
// Everything is drawn from one seed with a fixed-algorithm generator
// (mt19937_64), so a seed gives the same corpus on every machine.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/data/dataset.h"

namespace saae {

struct DemoCorpusOptions {
  std::uint64_t seed = 1;
  int takes = 3;           // per (activity, emotion)
  float seconds = 4.0f;    // clip length; takes vary it by +-0.5 s
  float fps = 30.0f;
};

// The label lists, in corpus order.
std::vector<std::string> demo_activities();
std::vector<std::string> demo_emotions();

// The demo skeleton with body proportions scaled: `scale` for the whole
// body, `leg` and `arm` further for the limbs (1 = the 170 cm reference).
Skeleton demo_skeleton(float scale = 1.0f, float leg = 1.0f, float arm = 1.0f);

// The corpus as labelled motions, named ACTIVITY_EMOTION_TAKE (take from 1).
// Throws saae::Error on non-positive takes, seconds or fps.
std::vector<LabelledMotion> demo_motions(const DemoCorpusOptions& options = {});

// The corpus as a Dataset (source and layout "demo").
Dataset make_demo_corpus(const DemoCorpusOptions& options = {}, const DatasetOptions& dataset_options = {});

// Write the corpus into `dir` (created if needed) as NAME.bvh files and a
// labels.csv, which is written last so that a folder with a labels.csv is a
// complete corpus. Every file is written atomically. Returns the clip count;
// throws saae::Error naming the file that could not be written.
int save_demo_corpus(const std::string& dir, const DemoCorpusOptions& options = {});

}  // namespace saae
