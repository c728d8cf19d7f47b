// runInChild (src/volume/child_process.h), which the DICOM reader uses so that GDCM's
// assertions end a child process and not the caller: messages arrive whole and in order, the
// child's exceptions come back as the same kind of Error, and a child that aborts, crashes,
// exits early or hangs becomes the caller's `died` with how it ended and its last words.

#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "smurf/core/error.h"
#include "volume/child_process.h"

namespace smurf::detail {
namespace {

using namespace std::chrono_literals;

// How the child ended, as `died` was told; "(finished)" when it was not called.
std::string endOf(const std::function<void(ChildChannel&)>& work, std::chrono::milliseconds quiet = 10s) {
  struct Died {
    std::string how;
  };
  try {
    runInChild(work, [](std::string_view) {}, [](const std::string& how) { throw Died{how}; }, quiet);
  } catch (const Died& d) {
    return d.how;
  }
  return "(finished)";
}

// The process's open file descriptors: runInChild closes each of its own, however it ends.
std::size_t openDescriptors() {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
  return n;
}

TEST(RunInChild, MessagesArriveWholeAndInOrder) {
  const std::size_t descriptors = openDescriptors();
  std::vector<std::string> got;
  const std::string big(5'000'000, 'x');  // more than a pipe holds: sent while the parent reads
  runInChild(
      [&](ChildChannel& c) {
        c.send("first");
        c.send("");
        c.send(big);
        c.send(std::string("a\0b", 3));
      },
      [&](std::string_view m) { got.emplace_back(m); }, [](const std::string& how) { throw Error(how); }, 10s);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0], "first");
  EXPECT_EQ(got[1], "");
  EXPECT_EQ(got[2], big);
  EXPECT_EQ(got[3], std::string("a\0b", 3));
  EXPECT_EQ(openDescriptors(), descriptors);
}

TEST(RunInChild, TheChildsExceptionsComeBackAsTheSameKind) {
  const auto run = [](const std::function<void()>& thrower) {
    runInChild([&](ChildChannel&) { thrower(); }, [](std::string_view) {}, [](const std::string& how) { throw Error(how); },
               10s);
  };
  try {
    run([] { throw FileError("'a.dcm': PixelData: broken"); });
    ADD_FAILURE() << "no exception";
  } catch (const FileError& e) {
    EXPECT_STREQ(e.what(), "'a.dcm': PixelData: broken");
  }
  EXPECT_THROW(run([] { throw InvalidArgument("x"); }), InvalidArgument);
  EXPECT_THROW(run([] { throw NumericalError("x"); }), NumericalError);
  try {
    run([] { throw std::runtime_error("plain"); });
    ADD_FAILURE() << "no exception";
  } catch (const FileError&) {
    ADD_FAILURE() << "a plain exception came back as a FileError";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "plain");
  }
}

TEST(RunInChild, AnAbortIsReportedWithTheChildsLastWords) {
  // What the child writes to its standard error is captured, not shown: only `died` has it.
  ::testing::internal::CaptureStderr();
  const std::string how = endOf([](ChildChannel& c) {
    c.send("one slice");
    std::fprintf(stderr, "decoder.cxx:792: chatter\ndecoder.cxx:793: Assertion `numcomps == 1' failed.\n");
    std::abort();
  });
  const std::string shown = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(how, "was stopped by signal 6 (Aborted): decoder.cxx:793: Assertion `numcomps == 1' failed.");
  EXPECT_EQ(shown, "");
}

// The caller's own handler of a fatal signal (a sanitizer's, a crash reporter's, a fuzzer's,
// which would write its report for the caller) does not run in the child.
void callersHandler(int) {
  static const char said[] = "the caller's handler ran\n";
  [[maybe_unused]] const auto n = ::write(STDERR_FILENO, said, sizeof said - 1);
  ::_exit(1);
}

TEST(RunInChild, CrashesAndEarlyExitsAreReported) {
  struct sigaction mine {}, before {};
  mine.sa_handler = callersHandler;
  ::sigaction(SIGSEGV, &mine, &before);
  const std::string segv = endOf([](ChildChannel&) { ::raise(SIGSEGV); });
  ::sigaction(SIGSEGV, &before, nullptr);
  EXPECT_EQ(segv, "was stopped by signal 11 (Segmentation fault)");
  EXPECT_EQ(endOf([](ChildChannel&) { ::_exit(7); }), "exited with status 7 before it finished");
}

TEST(RunInChild, AChildThatSendsNothingIsStopped) {
  const auto start = std::chrono::steady_clock::now();
  const std::string how = endOf([](ChildChannel& c) {
    c.send("one slice");
    for (;;) std::this_thread::sleep_for(1s);
  }, 300ms);
  EXPECT_EQ(how, "sent nothing for 300 ms and was stopped");
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
  // Chatter on its standard error does not keep a child that sends nothing alive.
  const auto again = std::chrono::steady_clock::now();
  const std::string chatty = endOf([](ChildChannel&) {
    for (;;) {
      std::fprintf(stderr, "Warning: still trying\n");
      std::this_thread::sleep_for(20ms);
    }
  }, 300ms);
  EXPECT_EQ(chatty, "sent nothing for 300 ms and was stopped: Warning: still trying");
  EXPECT_LT(std::chrono::steady_clock::now() - again, 5s);
}

TEST(RunInChild, AnErrorInTheParentStopsTheChild) {
  const std::size_t descriptors = openDescriptors();
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THROW(runInChild(
                   [](ChildChannel& c) {
                     c.send("a slice the parent refuses");
                     for (;;) std::this_thread::sleep_for(1s);
                   },
                   [](std::string_view m) { throw FileError(std::string(m)); }, [](const std::string& how) { throw Error(how); },
                   60s),
               FileError);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);  // not the 60 s of the time limit
  EXPECT_EQ(openDescriptors(), descriptors);
  EXPECT_EQ(endOf([](ChildChannel&) { std::abort(); }).substr(0, 22), "was stopped by signal ");
  EXPECT_EQ(openDescriptors(), descriptors);
}

}  // namespace
}  // namespace smurf::detail
