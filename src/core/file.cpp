#include "core/file.h"

#include <dirent.h>
#include <fcntl.h>
#include <limits.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "radatlas/common.h"

namespace radatlas {

namespace fs = std::filesystem;

namespace {

std::string reason(int err) { return std::strerror(err); }

// "a directory", "a FIFO", ... for messages about what sits at a path.
const char* kindOf(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

std::string tempPathFor(const std::string& target) {
  // pid in the name: two processes writing the same target never share a temporary.
  return target + ".tmp" + std::to_string(::getpid());
}

// Permission bits of an existing regular target, or -1 when there is none.
int existingMode(const std::string& target) {
  struct stat st;
  if (::stat(target.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return -1;
  return int(st.st_mode & 07777);
}

void commit(const std::string& path, const std::string& tmp, const std::string& target) {
  if (::rename(tmp.c_str(), target.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw Error(path + ": cannot rename the temporary file into place: " + reason(e), Error::System);
  }
}

// The registry of TemporaryGuard: fixed storage, so that the signal handler needs no allocation.
constexpr int kSlots = 64;
enum : int { kFree = 0, kClaimed = 1, kFile = 2, kDirectory = 3 };
std::atomic<int> slotState[kSlots];
char slotPath[kSlots][PATH_MAX];

}  // namespace

TemporaryGuard::TemporaryGuard(const std::string& path, bool directory) : slot_(-1) {
  if (path.size() >= PATH_MAX) return;
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (!slotState[i].compare_exchange_strong(expected, kClaimed)) continue;
    std::memcpy(slotPath[i], path.c_str(), path.size() + 1);
    slotState[i].store(directory ? kDirectory : kFile);
    slot_ = i;
    return;
  }
}

TemporaryGuard::~TemporaryGuard() {
  if (slot_ >= 0) slotState[slot_].store(kFree);
}

void removeTemporariesNow() {
  for (int i = 0; i < kSlots; ++i)
    if (slotState[i].load() == kFile) ::unlink(slotPath[i]);
  for (int i = 0; i < kSlots; ++i) {
    if (slotState[i].load() != kDirectory) continue;
    const int fd = ::open(slotPath[i], O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
      // getdents64 straight from the kernel: readdir may allocate, which a handler must not.
      alignas(8) static char buf[8192];
      for (;;) {
        const long n = ::syscall(SYS_getdents64, fd, buf, sizeof buf);
        if (n <= 0) break;
        for (long at = 0; at < n;) {
          struct Entry { uint64_t ino; int64_t off; unsigned short reclen; unsigned char type; char name[1]; };
          const Entry* e = reinterpret_cast<const Entry*>(buf + at);
          if (!(e->name[0] == '.' && (e->name[1] == 0 || (e->name[1] == '.' && e->name[2] == 0))))
            ::unlinkat(fd, e->name, 0);
          at += e->reclen;
        }
      }
      ::close(fd);
    }
    ::rmdir(slotPath[i]);
  }
}

std::string outputTarget(const std::string& path) {
  if (path.empty()) throw Error("output path is empty");
  std::string p = path;
  // 40 links, as the kernel's own limit: a loop of links is refused rather than followed forever.
  for (int hops = 0; hops <= 40; ++hops) {
    struct stat st;
    if (::lstat(p.c_str(), &st) != 0) {
      // Nothing there yet. A folder that does not exist is the caller's path to fix (said before
      // any work, not as a failure to create the file after it); other reasons create reports.
      const fs::path parent = fs::path(p).parent_path();
      std::error_code ec;
      if (!parent.empty() && !fs::exists(parent, ec) && !ec)
        throw Error(path + ": the folder " + parent.string() + " does not exist");
      return p;
    }
    if (S_ISREG(st.st_mode)) return p;
    if (!S_ISLNK(st.st_mode))
      throw Error(path + (p == path ? "" : " (a link to " + p + ")") + ": exists and is " + kindOf(st.st_mode) +
                  "; refusing to replace it with a file");
    std::error_code ec;
    fs::path to = fs::read_symlink(p, ec);
    if (ec) throw Error(path + ": cannot read the symbolic link: " + ec.message(), Error::System);
    p = (to.is_absolute() ? to : fs::path(p).parent_path() / to).string();
  }
  throw Error(path + ": too many levels of symbolic links");
}

void writeFileAtomicStreamed(const std::string& path, const std::function<void(const FileSink& write)>& produce) {
  const std::string target = outputTarget(path);
  const std::string tmp = tempPathFor(target);
  const int mode = existingMode(target);
  ::unlink(tmp.c_str());  // a stale temporary of an earlier process with our pid
  const TemporaryGuard guard(tmp, false);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw Error(path + ": cannot create file: " + reason(errno), Error::System);
  int err = 0;
  // A failed write ends the production at once (the catch below removes the temporary): nothing
  // after it, such as a companion file written at the end, is made for an output that will fail.
  const FileSink write = [&](const void* data, size_t size) {
    const char* p = static_cast<const char*>(data);
    size_t left = size;
    while (left > 0 && !err) {
      const ssize_t n = ::write(fd, p, left);
      if (n < 0) {
        if (errno != EINTR) err = errno;
        continue;
      }
      if (n == 0) err = EIO;
      p += n;
      left -= size_t(n);
    }
    if (err) throw Error(path + ": write failed: " + reason(err), Error::System);
  };
  try {
    produce(write);
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (!err && mode >= 0 && ::fchmod(fd, mode_t(mode)) != 0) err = errno;
  if (::close(fd) != 0 && !err) err = errno;
  if (err) {
    ::unlink(tmp.c_str());
    throw Error(path + ": write failed: " + reason(err), Error::System);
  }
  commit(path, tmp, target);
}

void writeFileAtomic(const std::string& path, const void* data, size_t size) {
  writeFileAtomicStreamed(path, [&](const FileSink& write) { write(data, size); });
}

void writeFileAtomicWith(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
  const std::string target = outputTarget(path);
  const std::string tmp = tempPathFor(target);
  const int mode = existingMode(target);
  ::unlink(tmp.c_str());
  const TemporaryGuard guard(tmp, false);
  try {
    write(tmp);
  } catch (const Error& e) {
    ::unlink(tmp.c_str());
    if (e.kind() == Error::Input) throw;
    throw Error(path + ": write failed: " + e.what(), Error::System);
  } catch (const std::exception& e) {
    ::unlink(tmp.c_str());
    throw Error(path + ": write failed: " + e.what(), Error::System);
  }
  struct stat st;
  if (::lstat(tmp.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
    ::unlink(tmp.c_str());
    throw Error(path + ": write failed: the temporary file is missing", Error::System);
  }
  if (mode >= 0 && ::chmod(tmp.c_str(), mode_t(mode)) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw Error(path + ": cannot set permissions: " + reason(e), Error::System);
  }
  commit(path, tmp, target);
}

bool isRegularFile(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string readRegularFile(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    const int e = errno;
    if (e == ENOENT || e == ENOTDIR) throw Error(path + ": no such file");
    throw Error(path + ": cannot read file: " + reason(e), e == EACCES ? Error::Input : Error::System);
  }
  if (!S_ISREG(st.st_mode)) throw Error(path + ": is " + std::string(kindOf(st.st_mode)) + ", not a file");
  // Non-blocking, and checked again after opening: the path may have been swapped for a FIFO
  // between stat and open, and opening a FIFO for reading would otherwise wait for a writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    throw Error(path + ": cannot read file: " + reason(e), e == EACCES ? Error::Input : Error::System);
  }
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error(path + ": is not a regular file");
  }
  std::string data;
  data.reserve(size_t(st.st_size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      throw Error(path + ": read failed: " + reason(e), Error::System);
    }
    if (n == 0) break;
    data.append(buf, size_t(n));
  }
  ::close(fd);
  return data;
}

std::string resolveInside(const std::string& referrer, const std::string& ref, const std::string& what,
                          bool allowOutside) {
  const std::string quoted = what + " '" + (ref.size() > 200 ? ref.substr(0, 200) + "..." : ref) + "'";
  if (ref.empty()) throw Error(referrer + ": " + what + " is an empty path");
  if (ref.find('\0') != std::string::npos) throw Error(referrer + ": " + quoted + " contains a NUL byte");
  const fs::path folder = fs::path(referrer).parent_path();
  const fs::path r(ref);
  if (r.is_absolute()) {
    if (allowOutside) return ref;
    throw Error(referrer + ": " + quoted + " is an absolute path (only paths inside the file's folder are read; "
                "ImportOptions::allowOutsidePaths allows it)");
  }
  const fs::path joined = folder.empty() ? r : folder / r;
  if (allowOutside) return joined.string();
  // Both sides with symlinks followed, so neither `..` nor a link leads out of the folder.
  std::error_code ec;
  const fs::path base = fs::weakly_canonical(fs::absolute(folder.empty() ? fs::path(".") : folder), ec);
  const fs::path full = ec ? fs::path() : fs::weakly_canonical(fs::absolute(joined), ec);
  bool inside = !ec;
  if (inside) {
    auto b = base.begin(), f = full.begin();
    for (; b != base.end() && f != full.end(); ++b, ++f)
      if (*b != *f) break;
    inside = b == base.end() && f != full.end();
  }
  if (!inside)
    throw Error(referrer + ": " + quoted + " lies outside the file's folder (only paths inside it are read; "
                "ImportOptions::allowOutsidePaths allows it)");
  return joined.string();
}

std::string percentEncode(const std::string& path) {
  static const char* kHex = "0123456789ABCDEF";
  std::string out;
  out.reserve(path.size());
  for (const char ch : path) {
    const unsigned char c = static_cast<unsigned char>(ch);
    const bool keep = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' ||
                      c == '.' || c == '_' || c == '~' || c == '/';
    if (keep) {
      out.push_back(ch);
    } else {
      out.push_back('%');
      out.push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 15]);
    }
  }
  return out;
}

std::string percentDecode(const std::string& s) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    const int hi = s[i] == '%' && i + 2 < s.size() ? hex(s[i + 1]) : -1;
    const int lo = hi >= 0 ? hex(s[i + 2]) : -1;
    if (lo >= 0) {
      out.push_back(char(hi * 16 + lo));
      i += 2;
    } else {
      out.push_back(s[i]);
    }
  }
  return out;
}

}  // namespace radatlas
