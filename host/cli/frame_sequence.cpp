#include "host/cli/frame_sequence.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <vector>

#include "host/error.h"

extern char** environ;

namespace bc::cli {

namespace {

bool is_video(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".mp4" || ext == ".webm";
}

int digits(int frames) {
  int d = 1;
  for (int n = std::max(frames - 1, 0); n >= 10; n /= 10) ++d;
  return std::max(4, d);
}

// An executable named `name` on PATH, as `command -v` finds it.
std::optional<std::string> on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::string dirs = path;
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, end - start);
    const std::string file = (dir.empty() ? std::string(".") : dir) + "/" + name;
    if (::access(file.c_str(), X_OK) == 0) return file;
    start = end + 1;
  }
  return std::nullopt;
}

}  // namespace

std::string numbered_path(const std::string& path, int index, int frames) {
  const std::filesystem::path p(path);
  char number[32];
  std::snprintf(number, sizeof number, "-%0*d", digits(frames), index);
  return (p.parent_path() / (p.stem().string() + number + p.extension().string())).string();
}

FrameSequence::FrameSequence(const OutputOptions& output, int frames, double fps)
    : base_(output), frames_(frames), fps_(fps) {
  if (is_video(base_.png)) {
    video_ = base_.png;
    base_.png = (std::filesystem::path(video_).parent_path() / (std::filesystem::path(video_).stem().string() + ".png"))
                    .string();
  }
}

void FrameSequence::frame_done(int i, const FrameOutput& frame, const Scene& scene, const VolumeInfo& info,
                               const std::string& volume, nlohmann::json extra) {
  OutputOptions o = base_;
  for (std::string* path : {&o.png, &o.exr, &o.stats})
    if (!path->empty()) *path = numbered_path(*path, i, frames_);
  extra["frame"] = i;
  extra["frames"] = frames_;
  write_outputs(o, frame, scene, info, volume, extra);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  const int done = i + 1;
  std::fprintf(stderr, "brickcast: frame %d/%d (%3.0f %%), %.1f s elapsed, ETA %.1f s\n", done, frames_,
               100.0 * done / frames_, elapsed, elapsed / done * (frames_ - done));
}

void FrameSequence::finish() {
  if (video_.empty()) return;
  const std::filesystem::path first(numbered_path(base_.png, 0, frames_));
  const std::filesystem::path pattern = first.parent_path() / (std::filesystem::path(base_.png).stem().string() +
                                                               "-%0" + std::to_string(digits(frames_)) + "d.png");
  const auto ffmpeg = on_path("ffmpeg");
  if (!ffmpeg) {
    std::fprintf(stderr,
                 "brickcast: %s not written: ffmpeg is not installed (Debian: apt-get install ffmpeg); the frames are "
                 "%s ... (%d PNG files)\n",
                 video_.c_str(), first.c_str(), frames_);
    return;
  }
  const bool webm = std::filesystem::path(video_).extension() == ".webm";
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", fps_);
  // yuv420p and even dimensions: what players expect of H.264; VP9 for WebM.
  // Exactly this run's frames (a longer earlier run's later frames may still be beside them),
  // encoded under a temporary name beside the video and renamed when ffmpeg succeeds, so a
  // failed or interrupted encode leaves no partial video under the name.
  const std::filesystem::path target(video_);
  const std::filesystem::path partial =
      target.parent_path() /
      ("." + target.stem().string() + ".partial-" + std::to_string(::getpid()) + target.extension().string());
  std::vector<std::string> args{
      "ffmpeg",        "-y", "-loglevel", "error",          "-framerate", rate,
      "-start_number", "0",  "-i",        pattern.string(), "-frames:v",  std::to_string(frames_)};
  const std::vector<std::string> codec =
      webm ? std::vector<std::string>{"-c:v", "libvpx-vp9", "-b:v", "0", "-crf", "32"}
           : std::vector<std::string>{"-c:v", "libx264", "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"};
  args.insert(args.end(), codec.begin(), codec.end());
  args.push_back(partial.string());
  std::string shown;
  for (const std::string& a : args) shown += (shown.empty() ? "" : " ") + a;
  std::printf("brickcast: encoding: %s\n", shown.c_str());
  std::fflush(stdout);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, ffmpeg->c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    throw Error("cannot run " + *ffmpeg + " to write " + video_);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::error_code ec;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::filesystem::remove(partial, ec);
    throw Error(video_ + ": ffmpeg failed (" + shown + "); the frames are " + first.string() + " ...");
  }
  std::filesystem::rename(partial, target, ec);
  if (ec) {
    std::filesystem::remove(partial, ec);
    throw Error("cannot write " + video_ + ": " + ec.message());
  }
  std::printf("  wrote %s\n", video_.c_str());
}

}  // namespace bc::cli
