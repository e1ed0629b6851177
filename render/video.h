// render/video.h: preview videos of rendered frames, to show a result to
// someone who has no studio: an H.264 MP4 through ffmpeg, or an animated GIF.
//
// ffmpeg is found at run time (it is a large program, and only this needs
// it): `$SAAE_FFMPEG` when set, else `ffmpeg` on `$PATH`. Frames go to its
// standard input as raw RGB over a socket (a write after ffmpeg has died
// then fails with an error instead of killing the process with SIGPIPE);
// ffmpeg writes a temporary file beside the target, which is renamed over
// it once ffmpeg succeeded, so a failure never leaves half a video. A GIF
// (render/gif.h) needs nothing installed. Both take frames one at a time, so
// a long clip is never held in memory as images.
#pragma once

#include <sys/types.h>

#include <memory>
#include <optional>
#include <string>

#include "render/gif.h"
#include "render/image.h"

namespace saae {

enum class VideoFormat { mp4, gif };

// From the file name's extension (.mp4 or .gif, any case); throws
// saae::Error naming the path for anything else.
VideoFormat video_format(const std::string& path);

// The ffmpeg to run, or empty when there is none. `$SAAE_FFMPEG` set to a
// path uses that file (set but empty: as if ffmpeg were not installed).
std::string find_ffmpeg();

// What to tell someone who asked for an MP4 without ffmpeg installed.
std::string ffmpeg_missing_message(const std::string& path);

struct VideoWriter {
  // Starts a video of w x h at `fps`. Throws saae::Error naming the path: an
  // extension other than .mp4 or .gif, an MP4 without ffmpeg, an MP4 of odd
  // width or height (H.264's 4:2:0 colour halves both), or ffmpeg failing to
  // start.
  VideoWriter(const std::string& path, int w, int h, double fps);
  // An unfinished video is abandoned: ffmpeg is stopped, nothing is written.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // The frame must be w x h; its alpha is ignored.
  void add_frame(const Image& frame);
  // Writes the file (waits for ffmpeg); throws saae::Error with ffmpeg's
  // own message when it failed.
  void finish();

  std::string path;
  VideoFormat format = VideoFormat::gif;
  int width = 0, height = 0;
  double fps = 30;
  int frames = 0;

 private:
  void abandon();
  std::string ffmpeg_log() const;
  std::optional<GifEncoder> gif_;
  pid_t pid_ = -1;         // ffmpeg
  int fd_ = -1;            // its standard input
  std::string tmp_, log_;  // the file ffmpeg writes, and its messages
  std::vector<unsigned char> rgb_;
  bool done_ = false;
};

}  // namespace saae
