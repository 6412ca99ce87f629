// The file access rules of core/file.h: outputs (atomic, never over a non-regular file,
// through symlinks, permission bits kept, write errors reported without leftovers) and inputs
// (regular files only without blocking, references confined to the referrer's folder).
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "core/file.h"
#include "radatlas/common.h"
#include "support/test_support.h"

namespace {

namespace fs = std::filesystem;
using radatlas::Error;

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

void put(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

size_t entries(const std::string& dir) {
  size_t n = 0;
  for (auto it = fs::directory_iterator(dir); it != fs::directory_iterator(); ++it) ++n;
  return n;
}

template <class F>
Error thrown(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no Error thrown";
  return Error("none");
}

TEST(CoreFile, WritesAtomicallyAndKeepsPermissionBits) {
  const std::string d = radatlas::test::tempDir(), p = d + "/a.txt";
  radatlas::writeFileAtomic(p, "one", 3);
  EXPECT_EQ(slurp(p), "one");
  ASSERT_EQ(::chmod(p.c_str(), 0600), 0);
  radatlas::writeFileAtomic(p, "two!", 4);
  EXPECT_EQ(slurp(p), "two!");
  struct stat st;
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  radatlas::writeFileAtomic(p, "", 0);  // an empty file is a file too
  EXPECT_EQ(slurp(p), "");
  EXPECT_EQ(entries(d), 1u);
}

TEST(CoreFile, StreamedWritesAreTheirPiecesInOrder) {
  const std::string d = radatlas::test::tempDir(), p = d + "/s.txt";
  radatlas::writeFileAtomicStreamed(p, [](const radatlas::FileSink& write) {
    write("ab", 2);
    write("", 0);
    write("cde", 3);
  });
  EXPECT_EQ(slurp(p), "abcde");
  // An exception from the producer: the old file stays, no temporary is left.
  EXPECT_THROW(radatlas::writeFileAtomicStreamed(p,
                                                 [](const radatlas::FileSink& write) {
                                                   write("xyz", 3);
                                                   throw Error("stop");
                                                 }),
               Error);
  EXPECT_EQ(slurp(p), "abcde");
  EXPECT_EQ(entries(d), 1u);
}

TEST(CoreFile, RefusesNonRegularTargetsAndKeepsThem) {
  const std::string d = radatlas::test::tempDir();
  ASSERT_EQ(::mkfifo((d + "/fifo").c_str(), 0644), 0);
  fs::create_directory(d + "/dir");
  fs::create_symlink("fifo", d + "/link-to-fifo");
  for (const std::string& p : {d + "/fifo", d + "/dir", std::string("/dev/null"), d + "/link-to-fifo"}) {
    Error e = thrown([&] { radatlas::writeFileAtomic(p, "x", 1); });
    EXPECT_EQ(e.kind(), Error::Input) << p;
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
  struct stat st;
  ASSERT_EQ(::lstat((d + "/fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_TRUE(fs::is_symlink(d + "/link-to-fifo"));
  EXPECT_EQ(entries(d), 3u);  // no temporaries
  // OpenEXR-style writers that open the file by name follow the same rules.
  Error e = thrown([&] { radatlas::writeFileAtomicWith(d + "/dir", [](const std::string&) {}); });
  EXPECT_EQ(e.kind(), Error::Input);
}

TEST(CoreFile, WritesThroughSymlinks) {
  const std::string d = radatlas::test::tempDir();
  fs::create_directory(d + "/real");
  put(d + "/real/target", "old");
  fs::create_symlink("real/target", d + "/link");
  fs::create_symlink("link", d + "/link2");  // a chain
  radatlas::writeFileAtomic(d + "/link2", "new", 3);
  EXPECT_TRUE(fs::is_symlink(d + "/link") && fs::is_symlink(d + "/link2"));
  EXPECT_EQ(slurp(d + "/real/target"), "new");
  // A dangling link creates its target.
  fs::create_symlink("real/fresh", d + "/dangling");
  radatlas::writeFileAtomicWith(d + "/dangling", [](const std::string& tmp) { put(tmp, "exr"); });
  EXPECT_TRUE(fs::is_symlink(d + "/dangling"));
  EXPECT_EQ(slurp(d + "/real/fresh"), "exr");
  EXPECT_EQ(entries(d + "/real"), 2u);
  // A loop of links is refused, not followed forever.
  fs::create_symlink("loop-b", d + "/loop-a");
  fs::create_symlink("loop-a", d + "/loop-b");
  EXPECT_EQ(thrown([&] { radatlas::outputTarget(d + "/loop-a"); }).kind(), Error::Input);
}

TEST(CoreFile, WriteErrorsAreSystemErrorsWithoutLeftovers) {
  const std::string d = radatlas::test::tempDir(), p = d + "/big";
  put(p, "old");
  // A file size limit makes write() fail with EFBIG (SIGXFSZ ignored), like a full disk.
  struct rlimit old;
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  auto* prev = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old;
  small.rlim_cur = 1000;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string data(5000, 'x');
  Error e = thrown([&] { radatlas::writeFileAtomic(p, data.data(), data.size()); });
  Error ew = thrown([&] {
    radatlas::writeFileAtomicWith(p, [&](const std::string& tmp) {
      std::ofstream f(tmp, std::ios::binary);
      f << data;
      f.flush();
      if (!f) throw std::runtime_error("stream write failed");
    });
  });
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, prev);
  EXPECT_EQ(e.kind(), Error::System);
  EXPECT_NE(std::string(e.what()).find(p + ": write failed"), std::string::npos) << e.what();
  EXPECT_EQ(ew.kind(), Error::System);
  EXPECT_NE(std::string(ew.what()).find(p), std::string::npos) << ew.what();
  EXPECT_EQ(slurp(p), "old");
  EXPECT_EQ(entries(d), 1u);
  // A folder that does not exist: the caller's path to fix (Input), named with the folder.
  Error m = thrown([&] { radatlas::writeFileAtomic(d + "/no/such/file", "x", 1); });
  EXPECT_EQ(m.kind(), Error::Input);
  EXPECT_NE(std::string(m.what()).find(d + "/no/such/file: the folder " + d + "/no/such does not exist"), std::string::npos)
      << m.what();
  EXPECT_EQ(entries(d), 1u);
}

TEST(CoreFile, ReadsOnlyRegularFilesAndNeverBlocksOnAFifo) {
  const std::string d = radatlas::test::tempDir();
  put(d + "/f", "bytes");
  EXPECT_EQ(radatlas::readRegularFile(d + "/f"), "bytes");
  ASSERT_EQ(::mkfifo((d + "/fifo").c_str(), 0644), 0);
  for (const std::string& p : {d + "/fifo", d, std::string("/dev/zero")}) {
    Error e = thrown([&] { radatlas::readRegularFile(p); });
    EXPECT_EQ(e.kind(), Error::Input) << p;
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
  Error e = thrown([&] { radatlas::readRegularFile(d + "/missing"); });
  EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
}

TEST(CoreFile, ReferencesResolveInsideTheReferrersFolder) {
  const std::string d = radatlas::test::tempDir();
  fs::create_directories(d + "/in/sub");
  put(d + "/in/a.bin", "a");
  put(d + "/secret", "s");
  fs::create_symlink("../secret", d + "/in/out-link");
  fs::create_symlink("a.bin", d + "/in/in-link");
  const std::string ref = d + "/in/scene.gltf";
  EXPECT_EQ(radatlas::resolveInside(ref, "a.bin", "buffer", false), d + "/in/a.bin");
  EXPECT_EQ(radatlas::resolveInside(ref, "sub/../a.bin", "buffer", false), d + "/in/sub/../a.bin");
  EXPECT_EQ(radatlas::resolveInside(ref, "in-link", "buffer", false), d + "/in/in-link");
  EXPECT_EQ(radatlas::resolveInside(ref, "missing.bin", "buffer", false), d + "/in/missing.bin");
  for (const std::string& bad : {std::string("../secret"), std::string("sub/../../secret"), std::string("out-link"),
                                 d + "/secret", std::string("."), std::string(""), std::string("a\0b", 3)}) {
    Error e = thrown([&] { radatlas::resolveInside(ref, bad, "buffer", false); });
    EXPECT_EQ(e.kind(), Error::Input) << bad;
    EXPECT_EQ(std::string(e.what()).rfind(ref + ": buffer", 0), 0u) << e.what();
  }
  EXPECT_EQ(radatlas::resolveInside(ref, "../secret", "buffer", true), d + "/in/../secret");
  EXPECT_EQ(radatlas::resolveInside(ref, d + "/secret", "buffer", true), d + "/secret");
  // A referrer in the working directory (no folder part).
  EXPECT_EQ(radatlas::resolveInside("scene.gltf", "a.bin", "buffer", false), "a.bin");
  EXPECT_THROW(radatlas::resolveInside("scene.gltf", "../a.bin", "buffer", false), Error);
}

TEST(CoreFile, PercentDecoding) {
  EXPECT_EQ(radatlas::percentDecode("%2e%2E/a%20b%2"), "../a b%2");
  EXPECT_EQ(radatlas::percentDecode("%zz%4"), "%zz%4");
  EXPECT_EQ(radatlas::percentDecode("%41%42"), "AB");
}

}  // namespace
