// SPDX-License-Identifier: BSD-3-Clause
// Reading from untrusted paths and atomic writing.
#include "imu/base/FileIO.h"

#include "ChildProcess.h"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <future>

#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using imu::io::FileError;

namespace
{
std::string tempDir(const std::string& name)
{
  const auto dir =
    fs::temp_directory_path() / ("imu_fileio_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string messageOf(const std::function<void()>& f)
{
  try
  {
    f();
  }
  catch (const FileError& e)
  {
    return e.what();
  }
  return "(no error)";
}

TEST(FileIO, SpecialFilesAreRefusedBeforeAnyRead)
{
  const std::string dir = tempDir("special");
  const std::string fifo = dir + "/x_motion.tsv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Without a writer, opening a FIFO for reading would block forever.
  auto m = std::async(
    std::launch::async, [&] { return messageOf([&] { imu::io::readRegularFile(fifo, 1000); }); });
  ASSERT_EQ(m.wait_for(std::chrono::seconds(5)), std::future_status::ready)
    << "reading a FIFO hung";
  EXPECT_NE(m.get().find("is a FIFO (named pipe), not a file"), std::string::npos);
  EXPECT_FALSE(imu::io::isRegularFile(fifo));
  EXPECT_EQ(imu::io::pathKind(fifo), imu::io::PathKind::Fifo);

  const std::string zero = dir + "/zero.json";
  fs::create_symlink("/dev/zero", zero);
  EXPECT_NE(messageOf([&] { imu::io::readRegularFile(zero, 1000); }).find("is a character device"),
    std::string::npos);
  EXPECT_NE(messageOf([&] { imu::io::readRegularFile(dir, 1000); }).find("is a directory"),
    std::string::npos);
  EXPECT_NE(messageOf([&] { imu::io::readRegularFile(dir + "/none", 1000); }).find("no such file"),
    std::string::npos);
  fs::remove_all(dir);
}

TEST(FileIO, SizeIsBoundedAndContentExact)
{
  const std::string dir = tempDir("size");
  const std::string f = dir + "/a.json";
  std::string content(5000, 'a');
  content[17] = '\0';
  {
    std::ofstream(f, std::ios::binary) << content;
  }
  EXPECT_EQ(imu::io::readRegularFile(f, 5000), content);
  EXPECT_NE(messageOf([&] { imu::io::readRegularFile(f, 4999); }).find("more than the 4999 bytes"),
    std::string::npos);
  // Links to regular files are followed (a dataset may link its recordings).
  fs::create_symlink(f, dir + "/link.json");
  EXPECT_EQ(imu::io::readRegularFile(dir + "/link.json", 5000), content);
  fs::remove_all(dir);
}

TEST(FileIO, AtomicFileReplacesOnlyOnCommit)
{
  const std::string dir = tempDir("atomic");
  const std::string f = dir + "/out.tsv";
  {
    std::ofstream(f) << "old\n";
  }
  {
    imu::io::AtomicFile a(f);
    a.write("new\n");
    // Not committed: the old file stays and no temporary file is left.
  }
  std::ifstream in(f);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  {
    imu::io::AtomicFile a(f);
    a.write("new\n");
    a.commit();
  }
  std::ifstream in2(f);
  std::getline(in2, line);
  EXPECT_EQ(line, "new");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  // Symbolic links and special files are not written through.
  fs::create_symlink("/tmp/imu_fileio_elsewhere", dir + "/link.tsv");
  EXPECT_NE(messageOf([&] { imu::io::AtomicFile a(dir + "/link.tsv"); }).find("symbolic link"),
    std::string::npos);
  fs::create_directory(dir + "/sub.tsv");
  EXPECT_NE(messageOf([&] { imu::io::AtomicFile a(dir + "/sub.tsv"); }).find("is a directory"),
    std::string::npos);
  EXPECT_NE(messageOf([&] { imu::io::AtomicFile a(dir + "/missing/x.tsv"); }).find("No such file"),
    std::string::npos);
  fs::remove_all(dir);
}

TEST(FileIO, AFullDiskLeavesTheOldFilesAndSaysWhy)
{
  // The file-size limit (RLIMIT_FSIZE) stands in for a full disk: writes fail
  // with EFBIG. In a child process, with SIGXFSZ ignored so it returns an error.
  const std::string dir = tempDir("full");
  const std::string a = dir + "/a.tsv", b = dir + "/b.tsv";
  {
    std::ofstream(a) << "old a\n";
    std::ofstream(b) << "old b\n";
  }
  const std::string msg = imu_test::inChildWithFileSizeLimit(4096,
    [&]
    {
      try
      {
        imu::io::AtomicFile fa(a), fb(b);
        fa.write("small\n");
        fb.write(std::string(1 << 16, 'x'));
        imu::io::AtomicFile::commitAll({ &fa, &fb });
      }
      catch (const FileError& e)
      {
        return std::string(e.what());
      }
      return std::string("(no error)");
    });
  EXPECT_NE(msg.find("b.tsv: write error: File too large"), std::string::npos) << msg;
  std::string line;
  std::ifstream ia(a), ib(b);
  std::getline(ia, line);
  EXPECT_EQ(line, "old a");
  std::getline(ib, line);
  EXPECT_EQ(line, "old b");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2)
    << "temporary files left";
  fs::remove_all(dir);
}
} // namespace
