// Temporary files beside their destination: committed, removed, and removed when the process
// is interrupted (the handler famc installs), so that no partial output is left behind.
#include "codec/io/temporary_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <string>
#include <vector>

#include "codec/io/file_io.h"
#include "tests/test_util.h"

namespace famc {
namespace {

using test::TempDir;

void write_text(TemporaryFile& t, const std::string& text) {
  ASSERT_EQ(::write(t.fd(), text.data(), text.size()), static_cast<ssize_t>(text.size()));
}

TEST(TemporaryFile, IsCreatedBesideItsDestinationAndCommittedOntoIt) {
  TempDir dir;
  auto t = TemporaryFile::create_beside(dir / "out.txt");
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->name().rfind(dir / "out.txt.famc-tmp-", 0), 0u) << t->name();
  write_text(*t, "frames 1\n");
  ASSERT_TRUE(t->commit(dir / "out.txt").ok());
  EXPECT_FALSE(t->exists());
  EXPECT_EQ(dir.files(), std::vector<std::string>{"out.txt"});
  EXPECT_EQ(test::read_text(dir / "out.txt"), "frames 1\n");
  remove_temporary_files();  // a committed file is no longer the registry's
  EXPECT_EQ(dir.files(), std::vector<std::string>{"out.txt"});
}

TEST(TemporaryFile, APreallocatedFileIsCutToWhatWasWritten) {
  TempDir dir;
  auto t = TemporaryFile::create_beside(dir / "out.txt");
  ASSERT_TRUE(t.ok()) << t.status().message();
  if (!preallocate(t->fd(), 1 << 20)) GTEST_SKIP() << "the file system cannot preallocate";
  struct stat st;
  ASSERT_EQ(::fstat(t->fd(), &st), 0);
  EXPECT_EQ(st.st_size, 1 << 20);
  write_text(*t, "frames 1\n");
  ASSERT_EQ(::ftruncate(t->fd(), 9), 0);
  ASSERT_TRUE(t->commit(dir / "out.txt").ok());
  EXPECT_EQ(test::read_text(dir / "out.txt"), "frames 1\n");
}

TEST(TemporaryFile, NotCommittedIsRemoved) {
  TempDir dir;
  {
    auto a = TemporaryFile::create_beside(dir / "a.txt");
    auto b = TemporaryFile::create_beside(dir / "a.txt");
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_NE(a->name(), b->name());
    EXPECT_EQ(dir.files().size(), 2u);
    b->remove();
    EXPECT_EQ(dir.files().size(), 1u);
    TemporaryFile moved = std::move(*a);
    EXPECT_FALSE(a->exists());
    EXPECT_TRUE(moved.exists());
  }
  EXPECT_TRUE(dir.files().empty());
}

TEST(TemporaryFile, AFailedRenameRemovesIt) {
  TempDir dir;
  auto t = TemporaryFile::create_beside(dir / "out.txt");
  ASSERT_TRUE(t.ok());
  const Status st = t->commit(dir / "no-such-folder/out.txt");
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_NE(st.message().find("no-such-folder/out.txt: cannot rename"), std::string::npos)
      << st.message();
  EXPECT_TRUE(dir.files().empty());
}

TEST(TemporaryFile, ACreationThatFailsSaysWhere) {
  TempDir dir;
  auto t = TemporaryFile::create_beside(dir / "missing/out.txt");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(
      t.status().message(),
      dir / "missing/out.txt: cannot create a temporary file beside it: No such file or directory");
  auto long_name = TemporaryFile::create_beside(dir / std::string(5000, 'x'));
  ASSERT_FALSE(long_name.ok());
  EXPECT_NE(long_name.status().message().find("File name too long"), std::string::npos);
}

TEST(TemporaryFile, ManyAtOnceAreAllTracked) {
  // More than one chunk of the registry's slots, freed and reused.
  TempDir dir;
  for (int round = 0; round < 2; ++round) {
    std::vector<TemporaryFile> files;
    for (int i = 0; i < 150; ++i) {
      auto t = TemporaryFile::create_beside(dir / ("f" + std::to_string(i)));
      ASSERT_TRUE(t.ok()) << t.status().message();
      files.push_back(std::move(*t));
    }
    EXPECT_EQ(dir.files().size(), 150u);
  }
  EXPECT_TRUE(dir.files().empty());
}

// The child creates files (one committed, two not) and is then killed by `sig` with the
// handler famc installs; returns its wait status.
int interrupted_child(const TempDir& dir, int sig, bool ignore_first) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (ignore_first) ::signal(sig, SIG_IGN);
    remove_temporary_files_on_interrupt();
    {
      auto kept = TemporaryFile::create_beside(dir / "kept.txt");
      auto a = TemporaryFile::create_beside(dir / "out.txt");
      PendingFiles b;
      const uint8_t bytes[] = {'x'};
      if (!kept.ok() || !kept->commit(dir / "kept.txt").ok() || !a.ok() ||
          !b.add(dir / "frame-1.obj", bytes, 1).ok())
        ::_exit(3);
      ::raise(sig);
    }  // only reached when the signal is ignored: the files remove themselves
    ::_exit(7);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(TemporaryFile, AnInterruptedProcessLeavesOnlyWhatItCommitted) {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    TempDir dir;
    const int status = interrupted_child(dir, sig, false);
    ASSERT_TRUE(WIFSIGNALED(status)) << "signal " << sig << ", status " << status;
    EXPECT_EQ(WTERMSIG(status), sig);  // the default action still ends it
    EXPECT_EQ(dir.files(), std::vector<std::string>{"kept.txt"}) << "signal " << sig;
  }
}

TEST(TemporaryFile, ASignalIgnoredAtStartStaysIgnored) {
  TempDir dir;
  const int status = interrupted_child(dir, SIGHUP, true);  // as under nohup
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 7);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"kept.txt"});
}

}  // namespace
}  // namespace famc
