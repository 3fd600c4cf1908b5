#pragma once
// H.264 MP4 video by piping raw RGBA frames to Debian's ffmpeg program
// (started with fork + execvp and an argument vector: nothing reaches a
// shell). The file is written under a temporary name and renamed on
// finish(), so a failed or abandoned recording leaves no partial MP4.
#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace rodcarry::ui {

// The ffmpeg program on PATH ("" when there is none).
std::string find_ffmpeg();

class VideoWriter {
 public:
  // Checks the path (InputError: not .mp4, directory missing or not
  // writable, no ffmpeg) and starts the encoder. Odd sizes are padded to even.
  VideoWriter(const std::string& path, int width, int height, int fps);
  ~VideoWriter();  // abandons an unfinished recording: ffmpeg stopped, temporary file removed
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // One frame, RGBA, top row first, of the size given (IoError if ffmpeg failed).
  void add(const std::vector<uint8_t>& rgba);
  // Ends the stream, waits for ffmpeg and renames the file into place
  // (IoError naming ffmpeg's complaint when it failed).
  void finish();
  int frames() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  void abandon();

  std::string path_, tmp_, log_;
  int width_, height_;
  int frames_ = 0;
  int pipe_ = -1;
  pid_t pid_ = -1;
  bool finished_ = false;
};

}  // namespace rodcarry::ui
