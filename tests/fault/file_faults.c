/* A test-only LD_PRELOAD shim that fails the k-th file operation of a job, for
 * tests/fault/file_fault_test.cpp. It sees only the files under one directory (the job's:
 * input, output, spool), never the loader's or the libraries' own files.
 *
 * Environment:
 *   VKROT_FAULT_DIR         absolute directory; operations on paths under it, and on the
 *                           descriptors opened there, are counted (nothing is done without it)
 *   VKROT_FAULT_OP          open | read | write | fsync | mmap | link | rename: the kind to fail
 *                           (open also counts openat, creat; fsync also fdatasync; link linkat;
 *                           rename renameat, renameat2)
 *   VKROT_FAULT_NTH         k >= 1: the k-th call of that kind fails (once)
 *   VKROT_FAULT_ERRNO       EIO | ENOSPC | EINTR (or a number)
 *   VKROT_FAULT_NO_TMPFILE  1: every open with O_TMPFILE under the directory fails with
 *                           EOPNOTSUPP, as on a file system without it (not counted)
 *   VKROT_FAULT_LOG         file the shim appends to: "fault OP K ERRNO PATH" when it fails a
 *                           call, and at exit "count OP N" per kind and "open-at-exit PATH" for
 *                           each descriptor of the directory still open
 *
 * Every call goes to the kernel directly (syscall(2)), never through dlsym: the shim then works
 * preloaded after the AddressSanitizer runtime, whose own interceptors call it.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <sys/types.h>
#include <unistd.h>

#define EXPORT __attribute__((visibility("default")))

enum Op { kOpen, kRead, kWrite, kFsync, kMmap, kLink, kRename, kOps };
static const char* const kOpNames[kOps] = {"open", "read", "write", "fsync",
                                           "mmap", "link", "rename"};

enum { kMaxFd = 4096, kMaxPath = 4096 };

static atomic_int gInit; /* 0: not yet, 1: in progress, 2: done */
static char gDir[kMaxPath];
static size_t gDirLen;
static int gFailOp = -1;
static long gFailNth;
static int gFailErrno;
static int gNoTmpfile;
static char gLog[kMaxPath];
static atomic_long gCounts[kOps];
static atomic_int gTracked[kMaxFd]; /* 1: a descriptor of a file under gDir */
static char gFdPath[kMaxFd][256];   /* for messages: the (possibly cut) path */

static long sys(long n, long a, long b, long c, long d, long e, long f) {
  return syscall(n, a, b, c, d, e, f);
}

extern char** environ;

static void init(void) {
  int expected = 0;
  if (atomic_load(&gInit) == 2) return;
  /* The sanitizer runtime calls read and write before the C library has set up the environment:
   * pass those through, and read the configuration once it is there. */
  if (!environ) return;
  if (!atomic_compare_exchange_strong(&gInit, &expected, 1)) {
    while (atomic_load(&gInit) != 2) {
    }
    return;
  }
  const char* dir = getenv("VKROT_FAULT_DIR");
  if (dir && dir[0] == '/' && strlen(dir) < sizeof gDir) {
    strcpy(gDir, dir);
    gDirLen = strlen(gDir);
    while (gDirLen > 1 && gDir[gDirLen - 1] == '/') gDir[--gDirLen] = '\0';
  }
  const char* op = getenv("VKROT_FAULT_OP");
  for (int i = 0; op && i < kOps; ++i) {
    if (strcmp(op, kOpNames[i]) == 0) gFailOp = i;
  }
  const char* nth = getenv("VKROT_FAULT_NTH");
  gFailNth = nth ? strtol(nth, NULL, 10) : 0;
  const char* err = getenv("VKROT_FAULT_ERRNO");
  if (err) {
    if (strcmp(err, "EIO") == 0)
      gFailErrno = EIO;
    else if (strcmp(err, "ENOSPC") == 0)
      gFailErrno = ENOSPC;
    else if (strcmp(err, "EINTR") == 0)
      gFailErrno = EINTR;
    else
      gFailErrno = (int)strtol(err, NULL, 10);
  }
  if (gFailErrno == 0) gFailErrno = EIO;
  const char* noTmpfile = getenv("VKROT_FAULT_NO_TMPFILE");
  gNoTmpfile = noTmpfile && strcmp(noTmpfile, "1") == 0;
  const char* log = getenv("VKROT_FAULT_LOG");
  if (log && strlen(log) < sizeof gLog) strcpy(gLog, log);
  atomic_store(&gInit, 2);
}

static void logLine(const char* a, const char* b, const char* c, const char* d, const char* e) {
  if (!gLog[0]) return;
  char line[kMaxPath + 128];
  size_t n = 0;
  const char* parts[] = {a, b, c, d, e};
  for (int i = 0; i < 5; ++i) {
    if (!parts[i]) continue;
    if (n > 0 && n < sizeof line - 1) line[n++] = ' ';
    for (const char* p = parts[i]; *p && n < sizeof line - 1; ++p) line[n++] = *p;
  }
  line[n++] = '\n';
  const int fd = (int)sys(SYS_openat, AT_FDCWD, (long)gLog,
                          O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644, 0, 0);
  if (fd < 0) return;
  sys(SYS_write, fd, (long)line, (long)n, 0, 0, 0);
  sys(SYS_close, fd, 0, 0, 0, 0, 0);
}

static void formatLong(long v, char* buf) {
  char tmp[24];
  int n = 0;
  if (v < 0) {
    *buf++ = '-';
    v = -v;
  }
  do {
    tmp[n++] = (char)('0' + v % 10);
    v /= 10;
  } while (v > 0);
  while (n > 0) *buf++ = tmp[--n];
  *buf = '\0';
}

/* Whether an absolute or cwd-relative path lies under gDir (the directory itself included). */
static int inDir(const char* path) {
  if (!gDirLen || !path) return 0;
  char full[kMaxPath];
  const char* p = path;
  if (path[0] != '/') {
    if (sys(SYS_getcwd, (long)full, sizeof full, 0, 0, 0, 0) < 0) return 0;
    size_t n = strlen(full);
    size_t m = strlen(path);
    if (n + 1 + m + 1 > sizeof full) return 0;
    full[n] = '/';
    memcpy(full + n + 1, path, m + 1);
    p = full;
  }
  return strncmp(p, gDir, gDirLen) == 0 && (p[gDirLen] == '/' || p[gDirLen] == '\0');
}

static int tracked(int fd) {
  return fd >= 0 && fd < kMaxFd && atomic_load(&gTracked[fd]);
}

/* Counts a call of kind `op` on the job's files; nonzero when this one is to fail. */
static int injectFault(int op, const char* what) {
  const long k = atomic_fetch_add(&gCounts[op], 1) + 1;
  if (op != gFailOp || k != gFailNth) return 0;
  char kText[24], errText[24];
  formatLong(k, kText);
  formatLong(gFailErrno, errText);
  logLine("fault", kOpNames[op], kText, errText, what ? what : "?");
  errno = gFailErrno;
  return 1;
}

static const char* fdPath(int fd) {
  return tracked(fd) ? gFdPath[fd] : "?";
}

static int doOpenat(int dirfd, const char* path, int flags, mode_t mode) {
  init();
  const int job = (dirfd == AT_FDCWD || path[0] == '/') && inDir(path);
  if (job && gNoTmpfile && (flags & O_TMPFILE) == O_TMPFILE) {
    errno = EOPNOTSUPP;
    return -1;
  }
  if (job && injectFault(kOpen, path)) return -1;
  const int fd = (int)sys(SYS_openat, dirfd, (long)path, flags, mode, 0, 0);
  if (job && fd >= 0 && fd < kMaxFd) {
    strncpy(gFdPath[fd], path, sizeof gFdPath[fd] - 1);
    gFdPath[fd][sizeof gFdPath[fd] - 1] = '\0';
    atomic_store(&gTracked[fd], 1);
  }
  return fd;
}

static mode_t modeArg(int flags, va_list ap) {
  return (flags & O_CREAT) || (flags & O_TMPFILE) == O_TMPFILE ? (mode_t)va_arg(ap, int) : 0;
}

EXPORT int open(const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = modeArg(flags, ap);
  va_end(ap);
  return doOpenat(AT_FDCWD, path, flags, mode);
}
EXPORT int open64(const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = modeArg(flags, ap);
  va_end(ap);
  return doOpenat(AT_FDCWD, path, flags, mode);
}
EXPORT int openat(int dirfd, const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = modeArg(flags, ap);
  va_end(ap);
  return doOpenat(dirfd, path, flags, mode);
}
EXPORT int openat64(int dirfd, const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = modeArg(flags, ap);
  va_end(ap);
  return doOpenat(dirfd, path, flags, mode);
}
EXPORT int __open_2(const char* path, int flags) {
  return doOpenat(AT_FDCWD, path, flags, 0);
}
EXPORT int __open64_2(const char* path, int flags) {
  return doOpenat(AT_FDCWD, path, flags, 0);
}
EXPORT int __openat_2(int dirfd, const char* path, int flags) {
  return doOpenat(dirfd, path, flags, 0);
}
EXPORT int __openat64_2(int dirfd, const char* path, int flags) {
  return doOpenat(dirfd, path, flags, 0);
}
EXPORT int creat(const char* path, mode_t mode) {
  return doOpenat(AT_FDCWD, path, O_CREAT | O_WRONLY | O_TRUNC, mode);
}
EXPORT int creat64(const char* path, mode_t mode) {
  return doOpenat(AT_FDCWD, path, O_CREAT | O_WRONLY | O_TRUNC, mode);
}

EXPORT int close(int fd) {
  if (fd >= 0 && fd < kMaxFd) atomic_store(&gTracked[fd], 0);
  return (int)sys(SYS_close, fd, 0, 0, 0, 0, 0);
}

EXPORT ssize_t read(int fd, void* buf, size_t n) {
  init();
  if (tracked(fd) && injectFault(kRead, fdPath(fd))) return -1;
  return sys(SYS_read, fd, (long)buf, (long)n, 0, 0, 0);
}
EXPORT ssize_t __read_chk(int fd, void* buf, size_t n, size_t bufSize) {
  (void)bufSize;
  return read(fd, buf, n);
}

EXPORT ssize_t write(int fd, const void* buf, size_t n) {
  init();
  if (tracked(fd) && injectFault(kWrite, fdPath(fd))) return -1;
  return sys(SYS_write, fd, (long)buf, (long)n, 0, 0, 0);
}

EXPORT int fsync(int fd) {
  init();
  if (tracked(fd) && injectFault(kFsync, fdPath(fd))) return -1;
  return (int)sys(SYS_fsync, fd, 0, 0, 0, 0, 0);
}
EXPORT int fdatasync(int fd) {
  init();
  if (tracked(fd) && injectFault(kFsync, fdPath(fd))) return -1;
  return (int)sys(SYS_fdatasync, fd, 0, 0, 0, 0, 0);
}

EXPORT void* mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) {
  init();
  if (!(flags & MAP_ANONYMOUS) && tracked(fd) && injectFault(kMmap, fdPath(fd))) {
    return MAP_FAILED;
  }
  return (void*)sys(SYS_mmap, (long)addr, (long)length, prot, flags, fd, (long)offset);
}
EXPORT void* mmap64(void* addr, size_t length, int prot, int flags, int fd, off_t offset) {
  return mmap(addr, length, prot, flags, fd, offset);
}

static int jobPaths(int dirA, const char* a, int dirB, const char* b) {
  return ((dirA == AT_FDCWD || a[0] == '/') && inDir(a)) ||
         ((dirB == AT_FDCWD || b[0] == '/') && inDir(b));
}

EXPORT int linkat(int olddir, const char* oldpath, int newdir, const char* newpath, int flags) {
  init();
  if (jobPaths(olddir, oldpath, newdir, newpath) && injectFault(kLink, newpath)) return -1;
  return (int)sys(SYS_linkat, olddir, (long)oldpath, newdir, (long)newpath, flags, 0);
}
EXPORT int link(const char* oldpath, const char* newpath) {
  return linkat(AT_FDCWD, oldpath, AT_FDCWD, newpath, 0);
}

EXPORT int renameat2(int olddir, const char* oldpath, int newdir, const char* newpath,
                     unsigned flags) {
  init();
  if (jobPaths(olddir, oldpath, newdir, newpath) && injectFault(kRename, newpath)) return -1;
  return (int)sys(SYS_renameat2, olddir, (long)oldpath, newdir, (long)newpath, (long)flags, 0);
}
EXPORT int renameat(int olddir, const char* oldpath, int newdir, const char* newpath) {
  return renameat2(olddir, oldpath, newdir, newpath, 0);
}
EXPORT int rename(const char* oldpath, const char* newpath) {
  return renameat2(AT_FDCWD, oldpath, AT_FDCWD, newpath, 0);
}

__attribute__((destructor)) static void reportCounts(void) {
  init();
  if (!gDirLen) return;
  for (int op = 0; op < kOps; ++op) {
    char n[24];
    formatLong(atomic_load(&gCounts[op]), n);
    logLine("count", kOpNames[op], n, NULL, NULL);
  }
  for (int fd = 0; fd < kMaxFd; ++fd) {
    if (atomic_load(&gTracked[fd])) logLine("open-at-exit", gFdPath[fd], NULL, NULL, NULL);
  }
}
