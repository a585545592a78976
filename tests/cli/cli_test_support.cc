#include "tests/cli/cli_test_support.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace nauplius::testing {

namespace {
std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

std::string TempPath(const std::string& name) {
  static std::atomic<int> counter{0};
  const auto dir =
      std::filesystem::temp_directory_path() / ("nauplius_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return (dir / (std::to_string(counter++) + "_" + name)).string();
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

// Splits `arguments` as a POSIX shell would for words: whitespace separates, '…' is literal,
// "…" keeps spaces and honours \" and \\, a backslash outside quotes escapes one character.
std::vector<std::string> SplitWords(const std::string& arguments) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false;
  for (std::size_t i = 0; i < arguments.size(); ++i) {
    const char c = arguments[i];
    if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) words.push_back(word), word.clear(), in_word = false;
      continue;
    }
    in_word = true;
    if (c == '\'') {
      const std::size_t end = arguments.find('\'', i + 1);
      word += arguments.substr(i + 1, end - i - 1);
      i = end;
    } else if (c == '"') {
      for (++i; i < arguments.size() && arguments[i] != '"'; ++i) {
        if (arguments[i] == '\\' && i + 1 < arguments.size() &&
            (arguments[i + 1] == '"' || arguments[i + 1] == '\\')) {
          ++i;
        }
        word += arguments[i];
      }
    } else if (c == '\\' && i + 1 < arguments.size()) {
      word += arguments[++i];
    } else {
      word += c;
    }
  }
  if (in_word) words.push_back(word);
  return words;
}

CommandResult RunNauplius(const std::string& arguments, const std::string& input) {
  const std::string out = TempPath("stdout"), err = TempPath("stderr"), in = TempPath("stdin");
  WriteFile(in, input);
  std::vector<std::string> words = SplitWords(arguments);
  words.insert(words.begin(), NAUPLIUS_EXECUTABLE);
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  // No shell: the program runs by posix_spawn with its stdin/stdout/stderr redirected.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, in.c_str(), O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int spawned =
      posix_spawn(&pid, NAUPLIUS_EXECUTABLE, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  CommandResult result;
  int raw = 0;
  if (spawned == 0 && waitpid(pid, &raw, 0) == pid) {
    result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }
  result.out = ReadAll(out);
  result.err = ReadAll(err);
  return result;
}

int LineCount(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  if (!text.empty() && text.back() != '\n') ++lines;
  return lines;
}

}  // namespace nauplius::testing
