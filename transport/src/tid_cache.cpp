// A cached gettid for Fast DDS, linked into every wingman program that runs a participant.
//
// Debian builds Fast DDS 2.9 with assertions on, and its WriterProxy then checks on every call
// that the calling thread holds the reader's mutex: assert(get_mutex_owner() == get_thread_id()),
// with get_thread_id() = syscall(__NR_gettid). A reader calls it for every sequence number it
// processes, those of a GAP included, so a Discovery Server client that is told "nothing for
// you" about thousands of other endpoints makes thousands of system calls, each expensive in a
// paravirtualised guest: a large share of a big formation's start
// (docs/performance.md#gettid-cache). This definition of syscall(2) takes precedence over libc's
// for the whole process (the executable's symbols come first): SYS_gettid is answered from a
// per-thread cache, everything else goes to libc's syscall unchanged. The cache is filled by the
// real system call on a thread's first use and cleared in a fork's child (its one thread has a
// new id), so it always holds the thread's true id: the assertion still checks what it checked.
#include <dlfcn.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <sys/types.h>
#include <unistd.h>

#include <cstdarg>

namespace {

thread_local pid_t t_tid = 0;

using SyscallFn = long (*)(long, ...);

SyscallFn libc_syscall() {
  static const SyscallFn fn = [] {
    void* p = ::dlsym(RTLD_NEXT, "syscall");
    return reinterpret_cast<SyscallFn>(p);
  }();
  return fn;
}

// Registered before main (and so before any fork): the child's thread gets its own id.
const int g_registered = [] {
  ::pthread_atfork(nullptr, nullptr, [] { t_tid = 0; });
  libc_syscall();
  return 0;
}();

}  // namespace

extern "C" long syscall(long number, ...) {
  if (number == SYS_gettid) {
    if (t_tid == 0) t_tid = static_cast<pid_t>(::gettid());
    return t_tid;
  }
  // syscall(2) takes at most six arguments, all register-sized: forward six (reading more
  // arguments than the caller passed reads unused argument registers or stack slots only).
  va_list ap;
  va_start(ap, number);
  long a[6];
  for (long& x : a) x = va_arg(ap, long);
  va_end(ap);
  return libc_syscall()(number, a[0], a[1], a[2], a[3], a[4], a[5]);
}
