#include "render/video.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/base/atomic_file.h"
#include "core/base/error.h"

extern char** environ;

namespace saae {

namespace fs = std::filesystem;

VideoFormat video_format(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".mp4") return VideoFormat::mp4;
  if (ext == ".gif") return VideoFormat::gif;
  throw Error(path + ": a video is written as .mp4 (H.264, through ffmpeg) or .gif (animated GIF)");
}

std::string find_ffmpeg() {
  if (const char* env = std::getenv("SAAE_FFMPEG")) {
    if (*env == 0) return {};
    return access(env, X_OK) == 0 ? std::string(env) : std::string();
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, end - start);
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/ffmpeg";
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return {};
}

std::string ffmpeg_missing_message(const std::string& path) {
  return path +
         ": an MP4 is encoded by ffmpeg, which is not installed (Debian's package 'ffmpeg': sudo "
         "apt-get "
         "install ffmpeg, or scripts/install-deps); an animated GIF (.gif) needs nothing";
}

VideoWriter::VideoWriter(const std::string& p, int w, int h, double rate)
    : path(p), format(video_format(p)), width(w), height(h), fps(rate) {
  if (w < 2 || h < 2)
    throw Error(path + ": a video of " + std::to_string(w) + "x" + std::to_string(h) +
                " is too small");
  if (!(rate > 0 && rate <= 240)) throw Error(path + ": the frame rate must be in (0, 240]");
  if (format == VideoFormat::gif) {
    gif_.emplace(w, h, rate);
    return;
  }
  if (w % 2 || h % 2)
    throw Error(
        path +
        ": an MP4 needs an even width and height (H.264's colour is at half resolution); got " +
        std::to_string(w) + "x" + std::to_string(h));
  const std::string ffmpeg = find_ffmpeg();
  if (ffmpeg.empty()) throw Error(ffmpeg_missing_message(path));
  const std::string stem = path + ".tmp-" + std::to_string(getpid());
  tmp_ = stem + ".mp4";
  log_ = stem + ".log";
  int sv[2];
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw Error(path + ": cannot make a socket for ffmpeg: " + std::strerror(errno));
  char size[32], fps_text[32];
  std::snprintf(size, sizeof size, "%dx%d", w, h);
  std::snprintf(fps_text, sizeof fps_text, "%.6g", rate);
  std::vector<std::string> args = {ffmpeg,      "-hide_banner", "-loglevel", "error",    "-y",
                                   "-f",        "rawvideo",     "-pix_fmt",  "rgb24",    "-s",
                                   size,        "-r",           fps_text,    "-i",       "-",
                                   "-an",       "-c:v",         "libx264",   "-pix_fmt", "yuv420p",
                                   "-movflags", "+faststart",   "-f",        "mp4",      tmp_};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, sv[1], 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  const int rc = posix_spawn(&pid_, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(sv[1]);
  if (rc != 0) {
    close(sv[0]);
    pid_ = -1;
    std::remove(log_.c_str());
    throw Error(path + ": cannot run " + ffmpeg + ": " + std::strerror(rc));
  }
  fd_ = sv[0];
  rgb_.resize(static_cast<std::size_t>(w) * h * 3);
}

VideoWriter::~VideoWriter() {
  if (!done_) abandon();
}

void VideoWriter::abandon() {
  done_ = true;
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
  }
  if (!tmp_.empty()) std::remove(tmp_.c_str());
  if (!log_.empty()) std::remove(log_.c_str());
}

std::string VideoWriter::ffmpeg_log() const {
  std::string text;
  try {
    text = read_file(log_);
  } catch (const std::exception&) {
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  if (text.size() > 600) text = "..." + text.substr(text.size() - 600);
  return text.empty() ? std::string("(no message)") : text;
}

void VideoWriter::add_frame(const Image& frame) {
  if (done_) throw Error(path + ": the video is already finished");
  if (frame.width != width || frame.height != height)
    throw Error(path + ": a frame of " + std::to_string(frame.width) + "x" +
                std::to_string(frame.height) + " in a video of " + std::to_string(width) + "x" +
                std::to_string(height));
  ++frames;
  if (gif_) {
    gif_->add_frame(frame);
    return;
  }
  for (std::size_t i = 0, n = static_cast<std::size_t>(width) * height; i < n; ++i) {
    rgb_[i * 3 + 0] = frame.rgba[i * 4 + 0];
    rgb_[i * 3 + 1] = frame.rgba[i * 4 + 1];
    rgb_[i * 3 + 2] = frame.rgba[i * 4 + 2];
  }
  std::size_t sent = 0;
  while (sent < rgb_.size()) {
    const ssize_t k = send(fd_, rgb_.data() + sent, rgb_.size() - sent, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      // ffmpeg stopped reading: it failed, and says why in its log.
      const std::string why = ffmpeg_log();
      abandon();
      throw Error(path + ": ffmpeg stopped: " + why);
    }
    sent += static_cast<std::size_t>(k);
  }
}

void VideoWriter::finish() {
  if (done_) throw Error(path + ": the video is already finished");
  if (frames == 0) {
    abandon();
    throw Error(path + ": a video needs at least one frame");
  }
  if (gif_) {
    done_ = true;
    write_file_atomic(path, gif_->finish());
    return;
  }
  close(fd_);
  fd_ = -1;
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string why = ffmpeg_log();
    abandon();
    throw Error(path + ": ffmpeg failed: " + why);
  }
  std::error_code ec;
  fs::rename(tmp_, path, ec);
  if (ec) {
    abandon();
    throw Error(path + ": cannot move the finished video into place: " + ec.message());
  }
  done_ = true;
  std::remove(log_.c_str());
}

}  // namespace saae
