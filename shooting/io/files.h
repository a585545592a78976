// Reading inputs and writing outputs the way docs/guarantees.md promises: inputs are regular
// files of bounded size (a directory, a device or /dev/zero is refused with a clear message);
// outputs are written whole or not at all (a temporary file in the same folder, then an
// atomic rename), and their paths are checked before any computation starts.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace nauplius::shooting {

// Largest input file read (guesses, case files, leg paths): far above any real trajectory
// (10⁵ rows of 13 numbers ≈ 25 MB).
inline constexpr std::size_t kMaxInputBytes = std::size_t(64) << 20;

// The whole file. Throws core::InputError naming `what` and the path when it does not exist,
// is a directory or not a regular file, is larger than kMaxInputBytes, or cannot be read
// (with the OS reason).
std::string ReadInputFile(const std::string& path, const std::string& what);

// Checks an output path before the computation: its extension is one of `extensions` (e.g.
// {".png", ".svg"}; empty: any), it is not a directory, and its folder exists and is writable.
// Throws core::InputError naming `option`.
void ValidateOutputPath(const std::string& path, const std::string& option,
                        const std::vector<std::string>& extensions = {});

// Writes `content` to `path` atomically. Throws core::IoError with the OS reason (disk full,
// permission) and leaves no file behind on failure.
void WriteFileAtomically(const std::string& path, const std::string& content);

// A temporary path in the folder of `path` (for programs that write the file themselves,
// such as gnuplot), removed on destruction unless Commit() renamed it to `path`.
class TemporaryOutput {
 public:
  explicit TemporaryOutput(const std::string& path, const std::string& suffix = "");
  ~TemporaryOutput();
  TemporaryOutput(const TemporaryOutput&) = delete;
  TemporaryOutput& operator=(const TemporaryOutput&) = delete;
  const std::string& path() const { return temporary_; }
  // Renames the temporary file to the final path. Throws core::IoError.
  void Commit();

 private:
  std::string final_, temporary_;
  bool committed_ = false;
};

// A file written piece by piece and made visible whole: Append() buffers (kWriteBuffer bytes)
// and writes to a temporary file in the same folder; Commit() syncs it and renames it to
// `path`. Destroyed without Commit() (an exception, a failed computation), the temporary file
// is removed. For outputs too large to hold in memory (flow --samples 10⁷: 2.3 GB of CSV).
// Throws core::IoError with the OS reason.
class AtomicFileWriter {
 public:
  static constexpr std::size_t kWriteBuffer = std::size_t(1) << 20;
  explicit AtomicFileWriter(const std::string& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  void Append(std::string_view text);
  void Commit();

 private:
  void Flush();
  void Fail();  // closes the descriptor and throws with the OS reason
  TemporaryOutput temporary_;
  std::string final_, buffer_;
  int fd_ = -1;
};

}  // namespace nauplius::shooting
