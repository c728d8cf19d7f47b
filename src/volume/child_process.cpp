#include "child_process.h"

#include <fcntl.h>
#include <linux/falloc.h>
#include <poll.h>
#include <sys/mman.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>

#include "smurf/core/error.h"

namespace smurf::detail {
namespace {

// A frame on the pipe: one byte of kind, eight of the payload's length (native order: both
// ends are one program). The payloads lie in a memory file (memfd), each from the first page
// boundary after the one before; the parent maps them where they are. On this project's
// 2-core VM a pipe moves about 160 MB/s and every wake-up of the other process costs about
// half a millisecond, so the bytes do not go through the pipe and the child never waits for
// the parent.
enum Kind : char {
  kMessage = 'M',
  kDone = 'D',
  kFileError = 'F',
  kInvalidArgument = 'I',
  kNumericalError = 'N',
  kError = 'E',
};
constexpr std::size_t kHeader = 9;
constexpr std::size_t kStderrKept = 4096;  // the tail of the child's standard error

std::uint64_t pageSize() {
  static const std::uint64_t page = std::uint64_t(::sysconf(_SC_PAGESIZE));
  return page;
}
// Where the payload after one of `size` bytes at `offset` starts.
std::uint64_t nextOffset(std::uint64_t offset, std::uint64_t size) {
  return (offset + size + pageSize() - 1) / pageSize() * pageSize();
}

// Writes all of `size` bytes, or ends the child: a parent that stopped reading wants no more.
void writeAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ::_exit(3);
    data += n;
    size -= std::size_t(n);
  }
}

// In the child: the payload of `size` bytes written by `fill` at `offset` of the memory file,
// then its frame.
void sendFrame(int frames, int payloads, std::uint64_t offset, Kind kind, std::size_t size,
               const std::function<void(char*)>& fill) {
  if (size > 0) {
    if (::ftruncate(payloads, off_t(offset + size)) != 0) ::_exit(4);
    void* to = ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, payloads, off_t(offset));
    if (to == MAP_FAILED) ::_exit(4);
    fill(static_cast<char*>(to));
    ::munmap(to, size);
  }
  char header[kHeader];
  header[0] = kind;
  const std::uint64_t length = size;
  std::memcpy(header + 1, &length, sizeof length);
  writeAll(frames, header, kHeader);
}

// Closes a descriptor once, however the parent leaves.
struct Fd {
  int fd = -1;
  ~Fd() { close(); }
  void close() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
};

// The child, killed and reaped unless it was reaped already.
struct Child {
  pid_t pid = -1;
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      reap();
    }
  }
  // Its wait status, or -1 when it cannot be had (SIGCHLD ignored: the kernel reaped it).
  int reap() {
    int status = 0;
    pid_t r;
    do {
      r = ::waitpid(pid, &status, 0);
    } while (r < 0 && errno == EINTR);
    pid = -1;
    return r < 0 ? -1 : status;
  }
};

std::string lastLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  const std::size_t start = text.find_last_of('\n');
  std::string line = start == std::string::npos ? text : text.substr(start + 1);
  if (line.size() > 400) line = "..." + line.substr(line.size() - 400);
  return line;
}

std::string howItEnded(int status) {
  if (status < 0) return "ended before it finished";
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* name = ::strsignal(sig);
    return "was stopped by signal " + std::to_string(sig) + (name ? std::string(" (") + name + ")" : std::string());
  }
  return "exited with status " + std::to_string(WEXITSTATUS(status)) + " before it finished";
}

// A payload of the memory file, mapped where the child wrote it; given back to the system
// when it has been read.
class Payload {
 public:
  Payload(int fd, std::uint64_t offset, std::size_t size) : fd_(fd), offset_(offset), size_(size) {
    if (size == 0) return;
    map_ = ::mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, off_t(offset));
    if (map_ == MAP_FAILED) throw Error(std::string("cannot map a child process's results: ") + std::strerror(errno));
  }
  ~Payload() {
    if (size_ == 0) return;
    ::munmap(map_, size_);
    ::fallocate(fd_, FALLOC_FL_PUNCH_HOLE | FALLOC_FL_KEEP_SIZE, off_t(offset_), off_t(size_));
  }
  Payload(const Payload&) = delete;
  Payload& operator=(const Payload&) = delete;
  std::string_view bytes() const { return size_ ? std::string_view(static_cast<const char*>(map_), size_) : std::string_view(); }

 private:
  int fd_;
  std::uint64_t offset_;
  std::size_t size_;
  void* map_ = nullptr;
};

[[noreturn]] void throwAs(Kind kind, const std::string& what) {
  switch (kind) {
    case kFileError: throw FileError(what);
    case kInvalidArgument: throw InvalidArgument(what);
    case kNumericalError: throw NumericalError(what);
    default: throw Error(what);
  }
}

[[noreturn]] void runChild(int frames, int payloads, int err, const std::function<void(ChildChannel&)>& work) {
  // Standard error goes to the parent's capture; standard output nowhere (a decoder's chatter
  // must not end up in the caller's output).
  ::dup2(err, STDERR_FILENO);
  const int null = ::open("/dev/null", O_WRONLY);
  if (null >= 0) ::dup2(null, STDOUT_FILENO);
  // The caller's handlers of fatal signals (a crash reporter's, a fuzzer's) are not the
  // child's: the child dies of them plainly and the parent reports it.
  for (int sig : {SIGPIPE, SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGTRAP}) ::signal(sig, SIG_DFL);
  ChildChannel channel(frames, payloads);
  auto end = [&](Kind kind, std::string_view what) {
    channel.finish(kind, what);
    ::_exit(0);
  };
  try {
    work(channel);
  } catch (const FileError& e) {
    end(kFileError, e.what());
  } catch (const InvalidArgument& e) {
    end(kInvalidArgument, e.what());
  } catch (const NumericalError& e) {
    end(kNumericalError, e.what());
  } catch (const std::exception& e) {
    end(kError, e.what());
  } catch (...) {
    end(kError, "an exception that is not a std::exception");
  }
  end(kDone, {});
  ::_exit(0);  // not reached: for the compiler, which cannot see that end() does not return
}

}  // namespace

void ChildChannel::send(std::string_view message) {
  send(message.size(), [&](char* to) { std::memcpy(to, message.data(), message.size()); });
}

void ChildChannel::send(std::size_t size, const std::function<void(char* to)>& fill) {
  sendFrame(frames_, payloads_, offset_, kMessage, size, fill);
  offset_ = nextOffset(offset_, size);
}

void ChildChannel::finish(char kind, std::string_view text) {
  sendFrame(frames_, payloads_, offset_, Kind(kind), text.size(), [&](char* to) { std::memcpy(to, text.data(), text.size()); });
}

void runInChild(const std::function<void(ChildChannel&)>& work, const std::function<void(std::string_view)>& receive,
                const std::function<void(const std::string& how)>& died, std::chrono::milliseconds quiet) {
  int dataPipe[2], errPipe[2];
  if (::pipe2(dataPipe, O_CLOEXEC) != 0) throw Error(std::string("cannot make a pipe: ") + std::strerror(errno));
  Fd dataIn{dataPipe[0]}, dataOut{dataPipe[1]};
  if (::pipe2(errPipe, O_CLOEXEC) != 0) throw Error(std::string("cannot make a pipe: ") + std::strerror(errno));
  Fd errIn{errPipe[0]}, errOut{errPipe[1]};
  Fd payloads{::memfd_create("smurf-child", MFD_CLOEXEC)};
  if (payloads.fd < 0) throw Error(std::string("cannot make a memory file: ") + std::strerror(errno));
  Child child;
  child.pid = ::fork();
  if (child.pid < 0) {
    child.pid = -1;
    throw Error(std::string("cannot start a child process: ") + std::strerror(errno));
  }
  if (child.pid == 0) runChild(dataOut.fd, payloads.fd, errOut.fd, work);
  dataOut.close();
  errOut.close();

  std::string buffer, stderrTail;  // frames not yet whole; the child's standard error
  std::uint64_t offset = 0;         // of the next payload in the memory file
  bool dataOpen = true, errOpen = true;
  auto end = [&](const std::string& how) {
    const std::string said = lastLine(stderrTail);
    died(said.empty() ? how : how + ": " + said);
    throw Error("runInChild: died() returned");  // a caller's bug, not the child's
  };
  char chunk[1 << 16];
  // The time limit runs from the last bytes of frames (what the child says on its standard
  // error does not count: a decoder repeating a warning is as stuck as a silent one).
  using Clock = std::chrono::steady_clock;
  Clock::time_point deadline = Clock::now() + quiet;
  while (dataOpen) {
    pollfd fds[2] = {{dataIn.fd, POLLIN, 0}, {errOpen ? errIn.fd : -1, POLLIN, 0}};
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
    const int ready = left.count() > 0 ? ::poll(fds, 2, int(left.count())) : 0;
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) throw Error(std::string("cannot wait for a child process: ") + std::strerror(errno));
    if (ready == 0) {
      ::kill(child.pid, SIGKILL);
      child.reap();
      end("sent nothing for " + std::to_string(quiet.count()) + " ms and was stopped");
    }
    if (errOpen && (fds[1].revents & (POLLIN | POLLHUP | POLLERR))) {
      const ssize_t n = ::read(errIn.fd, chunk, sizeof chunk);
      if (n > 0) {
        stderrTail.append(chunk, std::size_t(n));
        if (stderrTail.size() > 2 * kStderrKept) stderrTail.erase(0, stderrTail.size() - kStderrKept);
      } else if (n == 0 || errno != EINTR) {
        errOpen = false;
      }
    }
    if (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) {
      const ssize_t n = ::read(dataIn.fd, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        dataOpen = false;
        break;
      }
      buffer.append(chunk, std::size_t(n));
      deadline = Clock::now() + quiet;
      std::size_t at = 0;
      for (; buffer.size() - at >= kHeader; at += kHeader) {
        std::uint64_t size;
        std::memcpy(&size, buffer.data() + at + 1, sizeof size);
        const Kind kind = Kind(buffer[at]);
        const Payload payload(payloads.fd, offset, std::size_t(size));
        offset = nextOffset(offset, size);
        if (kind == kMessage) {
          receive(payload.bytes());
          continue;
        }
        child.reap();
        if (kind == kDone) return;
        throwAs(kind, std::string(payload.bytes()));
      }
      buffer.erase(0, at);
    }
  }
  // The pipe closed without the last frame: the child died. Its last words may still be in
  // the standard error pipe.
  const int status = child.reap();
  if (errOpen) {  // without waiting: another thread's child may hold the pipe's other end too
    ::fcntl(errIn.fd, F_SETFL, ::fcntl(errIn.fd, F_GETFL) | O_NONBLOCK);
    for (ssize_t n; (n = ::read(errIn.fd, chunk, sizeof chunk)) > 0;) stderrTail.append(chunk, std::size_t(n));
  }
  end(howItEnded(status));
}

}  // namespace smurf::detail
