// wingman_vm_costs: what the kernel charges for the things an agent does besides computing, on
// the machine it runs on: a page fault (first touch, copy-on-write after fork), the same pages
// populated in one call (MADV_POPULATE_WRITE), a periodic timer wake-up, a system call.
// In a paravirtualised guest a page fault is expensive, which is why the agents tune malloc the
// way they do (runtime/process.h, tune_malloc; the figures: docs/performance.md#machine).
//
// Prints medians over --repeat rounds; writes no files. Exit code 2 on a bad command line or when
// the kernel refuses a mapping. Linux only.
#include <sys/mman.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23  // Linux 5.14
#endif

namespace {

constexpr std::size_t kPage = 4096;

double now_s() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}
double cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

/// A private anonymous mapping of `bytes` in 4 KiB pages (no transparent huge pages, so that
/// every page is its own fault). Exits with 2 when the kernel refuses.
char* map_pages(std::size_t bytes) {
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) {
    std::fprintf(stderr, "error: mmap of %zu bytes: %s\n", bytes, std::strerror(errno));
    std::exit(2);
  }
  (void)madvise(p, bytes, MADV_NOHUGEPAGE);
  return static_cast<char*>(p);
}

void touch(char* p, std::size_t bytes, char v) {
  for (std::size_t i = 0; i < bytes; i += kPage) p[i] = v;
}

/// [us per page] of touching, populating (or -1 when the kernel has no MADV_POPULATE_WRITE),
/// and the copy-on-write versions of both in a forked child.
struct PageCosts {
  double fault = 0, populate = 0, cow_fault = 0, cow_populate = 0;
};

PageCosts page_costs(std::size_t pages) {
  const std::size_t bytes = pages * kPage;
  PageCosts c;
  char* a = map_pages(bytes);
  double t = now_s();
  touch(a, bytes, 1);
  c.fault = (now_s() - t) / static_cast<double>(pages) * 1e6;
  char* b = map_pages(bytes);
  t = now_s();
  const bool populate = madvise(b, bytes, MADV_POPULATE_WRITE) == 0;
  c.populate = populate ? (now_s() - t) / static_cast<double>(pages) * 1e6 : -1;
  if (!populate) touch(b, bytes, 1);
  int fds[2];
  if (pipe(fds) != 0) {
    std::fprintf(stderr, "error: pipe: %s\n", std::strerror(errno));
    std::exit(2);
  }
  const pid_t child = fork();
  if (child < 0) {
    std::fprintf(stderr, "error: fork: %s\n", std::strerror(errno));
    std::exit(2);
  }
  if (child == 0) {  // both mappings are shared with the parent now: every write copies
    double r[2];
    double s = now_s();
    touch(a, bytes, 2);
    r[0] = (now_s() - s) / static_cast<double>(pages) * 1e6;
    s = now_s();
    r[1] = populate && madvise(b, bytes, MADV_POPULATE_WRITE) == 0
               ? (now_s() - s) / static_cast<double>(pages) * 1e6
               : -1;
    _exit(write(fds[1], r, sizeof r) == static_cast<ssize_t>(sizeof r) ? 0 : 1);
  }
  close(fds[1]);
  double r[2] = {-1, -1};
  const bool got = read(fds[0], r, sizeof r) == static_cast<ssize_t>(sizeof r);
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  if (!got || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "error: the forked child did not report its timings\n");
    std::exit(2);
  }
  c.cow_fault = r[0];
  c.cow_populate = r[1];
  munmap(a, bytes);
  munmap(b, bytes);
  return c;
}

/// [us] of CPU per wake-up of a thread sleeping until the next multiple of `period_ms`.
double wake_cost(int period_ms, int wakes) {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  const double c0 = cpu_s();
  for (int i = 0; i < wakes; ++i) {
    t.tv_nsec += static_cast<long>(period_ms) * 1000000L;
    while (t.tv_nsec >= 1000000000L) {
      t.tv_nsec -= 1000000000L;
      ++t.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr);
  }
  return (cpu_s() - c0) / wakes * 1e6;
}

/// [us] per getppid, a system call that does nothing.
double syscall_cost(int calls) {
  const double t = now_s();
  for (int i = 0; i < calls; ++i) (void)syscall(SYS_getppid);
  return (now_s() - t) / calls * 1e6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "error: %s\nusage: wingman_vm_costs [--pages N (default 4096)] [--repeat N (default 3)]\n",
               why);
  std::exit(2);
}

int positive(const char* flag, const char* v) {
  char* end = nullptr;
  const long n = v ? std::strtol(v, &end, 10) : 0;
  if (!v || *end != '\0' || n < 1 || n > 1 << 20) usage((std::string(flag) + " needs a whole number from 1 to 1048576").c_str());
  return static_cast<int>(n);
}

}  // namespace

int main(int argc, char** argv) {
  int pages = 4096, repeat = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--pages") pages = positive("--pages", i + 1 < argc ? argv[++i] : nullptr);
    else if (a == "--repeat") repeat = positive("--repeat", i + 1 < argc ? argv[++i] : nullptr);
    else usage(("unknown argument '" + a + "'").c_str());
  }
  std::vector<double> f, p, cf, cp, w, s;
  for (int r = 0; r < repeat; ++r) {
    const PageCosts c = page_costs(static_cast<std::size_t>(pages));
    f.push_back(c.fault);
    p.push_back(c.populate);
    cf.push_back(c.cow_fault);
    cp.push_back(c.cow_populate);
    w.push_back(wake_cost(10, 200));
    s.push_back(syscall_cost(100000));
  }
  std::printf("page fault, first touch: %.2f us/page; populated in one call: %.2f us/page (%d pages)\n",
              median(f), median(p), pages);
  std::printf("page fault, copy-on-write after fork: %.2f us/page; populated in one call: %.2f us/page\n",
              median(cf), median(cp));
  std::printf("timer wake-up every 10 ms: %.1f us of CPU each; a system call (getppid): %.2f us\n",
              median(w), median(s));
  std::printf("(medians of %d rounds; -1: MADV_POPULATE_WRITE not supported)\n", repeat);
  return 0;
}
