#include "nauplius/shooting/io/files.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>

#include "nauplius/core/errors.h"

namespace nauplius::shooting {

namespace {

std::string OsReason() { return std::strerror(errno); }

std::string FolderOf(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

// A name unique within this process and unlikely to collide with another's.
std::string TemporaryName(const std::string& path, const std::string& suffix) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path p(path);
  return (std::filesystem::path(FolderOf(path)) /
          ("." + p.filename().string() + "." + std::to_string(::getpid()) + "." +
           std::to_string(counter++) + ".tmp" + suffix))
      .string();
}

// The process id in a name TemporaryName made (".NAME.PID.N.tmp[SUFFIX]"), or 0.
pid_t TemporaryOwner(const std::string& name) {
  if (name.size() < 2 || name[0] != '.') return 0;
  const std::size_t tmp = name.rfind(".tmp");
  if (tmp == std::string::npos) return 0;
  const std::size_t counter = name.rfind('.', tmp - 1);
  if (counter == std::string::npos || counter == 0) return 0;
  const std::size_t pid = name.rfind('.', counter - 1);
  if (pid == std::string::npos || pid == 0) return 0;
  const std::string digits = name.substr(pid + 1, counter - pid - 1);
  const std::string count = name.substr(counter + 1, tmp - counter - 1);
  auto all_digits = [](const std::string& t) {
    return !t.empty() && t.size() < 10 &&
           std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!all_digits(digits) || !all_digits(count)) return 0;
  return static_cast<pid_t>(std::stol(digits));
}

// Temporary files a killed run (SIGKILL, power loss) left in `folder`: our naming pattern and
// a process id that no longer exists (a live process with that id keeps its files). Once per
// folder and process; failures are ignored (another run may remove the same file).
void RemoveStaleTemporaries(const std::string& folder) {
  static std::mutex mutex;
  static std::set<std::string> cleaned;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (!cleaned.insert(folder).second) return;
  }
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    const pid_t owner = TemporaryOwner(name);
    if (owner <= 0 || owner == ::getpid()) continue;
    if (::kill(owner, 0) == 0 || errno != ESRCH) continue;
    if (!entry.is_regular_file(error)) continue;
    std::filesystem::remove(entry.path(), error);
  }
}

}  // namespace

std::string ReadInputFile(const std::string& path, const std::string& what) {
  const std::string where = what + " '" + path + "'";
  if (path.empty()) throw core::InputError(what + ": empty file name");
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    throw core::InputError("cannot read " + where + ": " + OsReason());
  }
  if (S_ISDIR(info.st_mode)) throw core::InputError(where + " is a directory");
  if (!S_ISREG(info.st_mode)) throw core::InputError(where + " is not a regular file");
  if (static_cast<std::size_t>(info.st_size) > kMaxInputBytes) {
    throw core::InputError(where + " is larger than " + std::to_string(kMaxInputBytes >> 20) +
                           " MB");
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw core::InputError("cannot read " + where + ": " + OsReason());
  std::string content;
  char buffer[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string reason = OsReason();
      ::close(fd);
      throw core::InputError("cannot read " + where + ": " + reason);
    }
    if (n == 0) break;
    content.append(buffer, static_cast<std::size_t>(n));
    // The size was checked, but a file may grow while it is read.
    if (content.size() > kMaxInputBytes) {
      ::close(fd);
      throw core::InputError(where + " is larger than " + std::to_string(kMaxInputBytes >> 20) +
                             " MB");
    }
  }
  ::close(fd);
  return content;
}

void ValidateOutputPath(const std::string& path, const std::string& option,
                        const std::vector<std::string>& extensions) {
  if (path.empty()) throw core::InputError(option + ": empty file name");
  for (char c : path) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      throw core::InputError(option + ": the file name contains a control character");
    }
  }
  const std::string extension = std::filesystem::path(path).extension().string();
  if (!extensions.empty() &&
      std::find(extensions.begin(), extensions.end(), extension) == extensions.end()) {
    std::string list;
    for (const std::string& e : extensions) list += (list.empty() ? "" : " or ") + e;
    throw core::InputError(option + " FILE must end in " + list + ", got '" + path + "'");
  }
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw core::InputError(option + " '" + path + "' is a directory");
  }
  const std::string folder = FolderOf(path);
  if (!std::filesystem::is_directory(folder, error)) {
    throw core::InputError(option + " '" + path + "': folder '" + folder + "' does not exist");
  }
  if (::access(folder.c_str(), W_OK) != 0) {
    throw core::InputError(option + " '" + path + "': cannot write in '" + folder +
                           "': " + OsReason());
  }
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  AtomicFileWriter writer(path);
  writer.Append(content);
  writer.Commit();
}

AtomicFileWriter::AtomicFileWriter(const std::string& path) : temporary_(path), final_(path) {
  fd_ = ::open(temporary_.path().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw core::IoError("cannot write '" + final_ + "': " + OsReason());
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void AtomicFileWriter::Fail() {
  const std::string reason = OsReason();
  ::close(fd_);
  fd_ = -1;
  throw core::IoError("cannot write '" + final_ + "': " + reason);
}

void AtomicFileWriter::Append(std::string_view text) {
  if (fd_ < 0) throw core::IoError("cannot write '" + final_ + "': already closed");
  buffer_.append(text);
  if (buffer_.size() >= kWriteBuffer) Flush();
}

void AtomicFileWriter::Flush() {
  std::size_t written = 0;
  while (written < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + written, buffer_.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) Fail();
    written += static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

void AtomicFileWriter::Commit() {
  if (fd_ < 0) throw core::IoError("cannot write '" + final_ + "': already closed");
  Flush();
  // Data on disk before the rename makes it visible (a crash leaves the old file or none).
  if (::fsync(fd_) != 0 && errno != EINVAL) Fail();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw core::IoError("cannot write '" + final_ + "': " + OsReason());
  temporary_.Commit();
}

TemporaryOutput::TemporaryOutput(const std::string& path, const std::string& suffix)
    : final_(path), temporary_(TemporaryName(path, suffix)) {
  RemoveStaleTemporaries(FolderOf(path));
}

TemporaryOutput::~TemporaryOutput() {
  if (!committed_) ::unlink(temporary_.c_str());
}

void TemporaryOutput::Commit() {
  if (std::rename(temporary_.c_str(), final_.c_str()) != 0) {
    throw core::IoError("cannot write '" + final_ + "': " + OsReason());
  }
  committed_ = true;
}

}  // namespace nauplius::shooting
