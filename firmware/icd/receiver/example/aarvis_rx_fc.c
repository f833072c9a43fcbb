/* aarvis-rx-fc: the receive side of a flight controller on Linux SocketCAN,
 * written against the receiver library alone (aarvis/icd/aarvis_rx.h), the
 * way an integrator's FC uses it (docs/icd.md, "The receiver library"):
 *
 *   - it owns a clock (CLOCK_MONOTONIC + --clock-offset-us: a clock aarvis
 *     does not have) and sends TIME_SYNC on it at --sync-hz, each frame
 *     carrying the transmit time of the previous one, taken from the kernel's
 *     stamp of its own frame's echo (CAN_RAW_RECV_OWN_MSGS, MSG_CONFIRM): "the
 *     time when the CAN driver reports the frame sent";
 *   - it feeds every received frame to aarvis_rx_feed with the kernel's
 *     receive stamp on that clock, and calls aarvis_rx_get on every
 *     DROGUE_TIME (one per aarvis cycle) and every --tick-ms;
 *   - it writes what the FC would steer on to --csv and prints the library's
 *     per-message E2E counts and the sample age on exit (--duration, SIGINT
 *     or SIGTERM).
 *
 *   aarvis-rx-fc IFACE [--base-id 0x300] [--sync-hz 10] [--clock-offset-us US]
 *                [--timeout-ms MS] [--tick-ms 20] [--duration S] [--csv FILE]
 *
 * The VM ground test (tests/vm) runs it in the emulated mission computer
 * beside aarvis-fw; its figures are the time-sync residual and the staleness
 * check. Ground/test tool: libc is fine here; the library itself uses none.
 * Built with _GNU_SOURCE (MSG_CONFIRM, recvmsg's cmsg macros). */
#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "aarvis/icd/aarvis_rx.h"

enum { kMaxAges = 16384, kMaxFramesPerWake = 64 };

typedef struct {
  const char* iface;
  uint32_t base_id;
  double sync_hz;
  int64_t clock_offset_us;
  int64_t timeout_ms; /* < 0: the library's defaults */
  int64_t tick_ms;
  double duration_s;
  const char* csv;
} options_t;

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) {
  (void)sig;
  g_stop = 1;
}

static int64_t clock_ns(clockid_t id) {
  struct timespec ts;
  clock_gettime(id, &ts);
  return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static int usage(const char* why) {
  (void)fprintf(stderr,
          "aarvis-rx-fc: %s\n"
          "usage: aarvis-rx-fc IFACE [--base-id ID] [--sync-hz HZ (0 = none, 1..10)]\n"
          "                    [--clock-offset-us US] [--timeout-ms MS] [--tick-ms MS]\n"
          "                    [--duration S] [--csv FILE]\n",
          why);
  return 2;
}

/* Whole-string number parse; 0 on garbage or out of [lo, hi]. */
static int parse_ll(const char* s, long long lo, long long hi, long long* out) {
  char* end = NULL;
  errno = 0;
  const long long v = strtoll(s, &end, 0);
  if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) return 0;
  *out = v;
  return 1;
}
static int parse_d(const char* s, double lo, double hi, double* out) {
  char* end = NULL;
  errno = 0;
  const double v = strtod(s, &end);
  if (errno != 0 || end == s || *end != '\0' || !(v >= lo && v <= hi)) return 0;
  *out = v;
  return 1;
}

static int parse_options(int argc, char** argv, options_t* o) {
  o->iface = NULL;
  o->base_id = 0x300;
  o->sync_hz = 10.0;
  o->clock_offset_us = 123456789012LL; /* ~34 h: plainly not aarvis's clock */
  o->timeout_ms = -1;
  o->tick_ms = 20;
  o->duration_s = 0.0;
  o->csv = NULL;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    if (a[0] != '-') {
      if (o->iface != NULL) return usage("more than one interface given");
      o->iface = a;
      continue;
    }
    if (i + 1 >= argc) return usage("an option without its value");
    const char* v = argv[++i];
    long long n = 0;
    if (strcmp(a, "--base-id") == 0) {
      if (!parse_ll(v, 0, 0x7F3, &n)) return usage("--base-id: 0 .. 0x7F3");
      o->base_id = (uint32_t)n;
    } else if (strcmp(a, "--sync-hz") == 0) {
      if (!parse_d(v, 0.0, 10.0, &o->sync_hz) || (o->sync_hz > 0.0 && o->sync_hz < 1.0)) {
        return usage("--sync-hz: 0 (none) or 1 .. 10 (docs/icd.md TIME_SYNC)");
      }
    } else if (strcmp(a, "--clock-offset-us") == 0) {
      if (!parse_ll(v, 0, 100000000000000LL, &n)) return usage("--clock-offset-us: 0 .. 1e14");
      o->clock_offset_us = n;
    } else if (strcmp(a, "--timeout-ms") == 0) {
      if (!parse_ll(v, 1, 60000, &n)) return usage("--timeout-ms: 1 .. 60000");
      o->timeout_ms = n;
    } else if (strcmp(a, "--tick-ms") == 0) {
      if (!parse_ll(v, 1, 1000, &n)) return usage("--tick-ms: 1 .. 1000");
      o->tick_ms = n;
    } else if (strcmp(a, "--duration") == 0) {
      if (!parse_d(v, 0.0, 86400.0, &o->duration_s)) return usage("--duration: 0 .. 86400 s");
    } else if (strcmp(a, "--csv") == 0) {
      o->csv = v;
    } else {
      return usage("unknown option");
    }
  }
  if (o->iface == NULL) return usage("no CAN interface given");
  return 0;
}

static int open_socket(const char* iface) {
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK, CAN_RAW);
  if (fd < 0) {
    (void)fprintf(stderr, "aarvis-rx-fc: socket(PF_CAN): %s\n", strerror(errno));
    return -1;
  }
  const int on = 1;
  struct sockaddr_can addr;
  memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = (int)if_nametoindex(iface);
  if (addr.can_ifindex == 0) {
    (void)fprintf(stderr, "aarvis-rx-fc: no interface '%s'\n", iface);
    close(fd);
    return -1;
  }
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof on) != 0 ||
      setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0 ||
      bind(fd, (struct sockaddr*)&addr, sizeof addr) != 0) {
    (void)fprintf(stderr, "aarvis-rx-fc: %s: %s\n", iface, strerror(errno));
    close(fd);
    return -1;
  }
  return fd;
}

/* The kernel's stamp of a frame (CLOCK_REALTIME) on CLOCK_MONOTONIC. The
 * two clocks are read in a monotonic bracket; a bracket wider than 20 us (the
 * process was preempted between the reads) is taken again, at most 4 times. */
static int64_t stamp_to_monotonic(int64_t rt_ns) {
  int64_t best_width = INT64_MAX, mono_at = 0, rt_at = 0;
  for (int i = 0; i < 4 && best_width > 20000; ++i) {
    const int64_t m0 = clock_ns(CLOCK_MONOTONIC);
    const int64_t rt = clock_ns(CLOCK_REALTIME);
    const int64_t m1 = clock_ns(CLOCK_MONOTONIC);
    if (m1 - m0 < best_width) {
      best_width = m1 - m0;
      mono_at = m0 + (m1 - m0) / 2;
      rt_at = rt;
    }
  }
  return mono_at - (rt_at - rt_ns);
}

static int cmp_i64(const void* a, const void* b) {
  const int64_t x = *(const int64_t*)a, y = *(const int64_t*)b;
  return (x > y) - (x < y);
}

typedef struct {
  aarvis_rx_t rx;
  options_t o;
  FILE* csv;
  int64_t timeout_us;
  /* TIME_SYNC */
  uint8_t sync_counter;
  int have_tx;      /* the last sent TIME_SYNC's echo was seen */
  int64_t last_tx_fc_us;
  unsigned sync_sent, sync_send_failures, sync_echoes;
  /* what the FC saw */
  unsigned cycles, cycles_by_sync[4], valid_while_stale, rx_errors;
  int64_t ages[kMaxAges];
  unsigned n_ages;
} fc_t;

static fc_t g_fc; /* one FC; static, not on the stack (the library state is ~1.2 KiB) */

static int64_t fc_us(const fc_t* fc, int64_t mono_ns) { return mono_ns / 1000 + fc->o.clock_offset_us; }

static void row(fc_t* fc, const char* kind, int64_t rt_ns, int64_t now_fc) {
  aarvis_rx_output_t out;
  aarvis_rx_get(&fc->rx, now_fc, &out);
  /* The library's promise, checked on every get: never valid on stale data. */
  if (out.valid && (out.age_us < 0 || out.age_us > fc->timeout_us ||
                    (out.sample_age_us >= 0 && out.sample_age_us > fc->timeout_us))) {
    ++fc->valid_while_stale;
  }
  if (strcmp(kind, "cycle") == 0) {
    ++fc->cycles;
    if (out.sync < 4) ++fc->cycles_by_sync[out.sync];
    if (out.time_valid && out.sync == AARVIS_RX_SYNC_SYNCED && fc->n_ages < kMaxAges) {
      fc->ages[fc->n_ages++] = out.sample_age_us;
    }
  }
  if (fc->csv != NULL) {
    (void)fprintf(fc->csv, "%s,%lld.%06lld,%lld,%u,%s,%u,%u,%u,%lld,%lld,%ld,%ld,%ld,%u,%u\n", kind,
            (long long)(rt_ns / 1000000000LL), (long long)((rt_ns % 1000000000LL) / 1000),
            (long long)now_fc, (unsigned)out.valid, aarvis_rx_status_name(out.e2e),
            (unsigned)out.state, (unsigned)out.sync, (unsigned)out.time_valid,
            (long long)out.sample_age_us, (long long)out.age_us, (long)out.x_mm, (long)out.y_mm,
            (long)out.z_mm, (unsigned)out.filter_resets, (unsigned)out.icd_version);
  }
}

static void send_sync(fc_t* fc, int fd) {
  struct can_frame f;
  memset(&f, 0, sizeof f);
  f.can_id = fc->o.base_id + AARVIS_RX_TIME_SYNC;
  f.can_dlc = 8;
  aarvis_rx_encode_time_sync(fc->have_tx ? (uint64_t)fc->last_tx_fc_us : 0U, fc->sync_counter,
                             f.data);
  if (write(fd, &f, sizeof f) == (ssize_t)sizeof f) {
    ++fc->sync_sent;
    fc->sync_counter = (uint8_t)((fc->sync_counter + 1U) & 0x0FU);
    fc->have_tx = 0; /* the next one carries this one's echo time, if it comes */
  } else {
    ++fc->sync_send_failures; /* link down, queue full: the next one tries again */
    fc->have_tx = 0;
  }
}

/* Reads up to kMaxFramesPerWake frames (bounded per wake-up). */
static void receive(fc_t* fc, int fd) {
  for (int i = 0; i < kMaxFramesPerWake; ++i) {
    struct can_frame f;
    struct iovec iov = {&f, sizeof f};
    char ctrl[CMSG_SPACE(sizeof(struct timespec))];
    struct msghdr msg;
    memset(&msg, 0, sizeof msg);
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = ctrl;
    msg.msg_controllen = sizeof ctrl;
    const ssize_t n = recvmsg(fd, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK) ++fc->rx_errors; /* e.g. ENETDOWN */
      return;
    }
    if (n != (ssize_t)sizeof f) continue;
    int64_t rt_ns = clock_ns(CLOCK_REALTIME);
    for (struct cmsghdr* c = CMSG_FIRSTHDR(&msg); c != NULL; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
        struct timespec ts;
        memcpy(&ts, CMSG_DATA(c), sizeof ts);
        rt_ns = (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
      }
    }
    const int64_t now_fc = fc_us(fc, stamp_to_monotonic(rt_ns));
    const int ext = (f.can_id & CAN_EFF_FLAG) != 0U;
    const uint32_t id = ext ? (f.can_id & CAN_EFF_MASK) : (f.can_id & CAN_SFF_MASK);
    if ((msg.msg_flags & MSG_CONFIRM) != 0) { /* our own frame, sent */
      if (!ext && id == fc->o.base_id + AARVIS_RX_TIME_SYNC) {
        fc->last_tx_fc_us = now_fc;
        fc->have_tx = 1;
        ++fc->sync_echoes;
      }
      continue;
    }
    const aarvis_rx_status_t st = aarvis_rx_feed(&fc->rx, id, ext, f.can_dlc, f.data, now_fc);
    if (!ext && id == fc->o.base_id + AARVIS_RX_DROGUE_TIME && aarvis_rx_accepted(st)) {
      row(fc, "cycle", rt_ns, now_fc); /* the cycle's last frame: POS, QUALITY, ... paired */
    }
  }
}

static void print_summary(fc_t* fc) {
  printf("aarvis-rx-fc: FC clock = CLOCK_MONOTONIC + %lld us; TIME_SYNC at %g Hz on 0x%03X\n",
         (long long)fc->o.clock_offset_us, fc->o.sync_hz,
         (unsigned)(fc->o.base_id + AARVIS_RX_TIME_SYNC));
  printf("aarvis-rx-fc: TIME_SYNC sent %u, send failures %u, echoes %u; receive errors %u\n",
         fc->sync_sent, fc->sync_send_failures, fc->sync_echoes, fc->rx_errors);
  for (int m = 0; m < AARVIS_RX_MESSAGE_COUNT; ++m) {
    const aarvis_rx_counts_t* c = &fc->rx.counts[m];
    if (c->frames == 0U) continue;
    printf("aarvis-rx-fc: message %s frames %u accepted %u initial %u lost %u repeated %u "
           "wrong_sequence %u sync %u wrong_crc %u wrong_data_id %u wrong_length %u bad_value %u\n",
           aarvis_rx_messages[m].name, c->frames, c->accepted, c->initial, c->lost, c->repeated,
           c->wrong_sequence, c->sync, c->wrong_crc, c->wrong_data_id, c->wrong_length,
           c->bad_value);
  }
  printf("aarvis-rx-fc: cycles %u (sync none %u, synced %u, holdover %u); valid while stale %u\n",
         fc->cycles, fc->cycles_by_sync[0], fc->cycles_by_sync[1], fc->cycles_by_sync[2],
         fc->valid_while_stale);
  if (fc->n_ages > 0U) {
    qsort(fc->ages, fc->n_ages, sizeof fc->ages[0], cmp_i64);
    const unsigned n = fc->n_ages;
    printf("aarvis-rx-fc: sample age while synced (FC receive - SampleTime), %u cycles: min %lld "
           "p50 %lld p99 %lld max %lld us\n",
           n, (long long)fc->ages[0], (long long)fc->ages[n / 2],
           (long long)fc->ages[(n * 99U) / 100U], (long long)fc->ages[n - 1]);
  } else {
    printf("aarvis-rx-fc: sample age while synced: no synced cycle\n");
  }
}

int main(int argc, char** argv) {
  fc_t* fc = &g_fc;
  const int bad = parse_options(argc, argv, &fc->o);
  if (bad != 0) return bad;
  if (!aarvis_rx_init(&fc->rx, fc->o.base_id)) return usage("--base-id refused by aarvis_rx_init");
  fc->timeout_us = (int64_t)fc->rx.config[AARVIS_RX_DROGUE_POS].timeout_us;
  if (fc->o.timeout_ms > 0) {
    /* A loop slower than 60 Hz (the emulated computer) needs a longer
     * timeout on the per-cycle messages; the status ones keep theirs. */
    for (int m = 0; m < AARVIS_RX_MESSAGE_COUNT; ++m) {
      if (fc->rx.config[m].timeout_us < (uint32_t)(fc->o.timeout_ms * 1000)) {
        fc->rx.config[m].timeout_us = (uint32_t)(fc->o.timeout_ms * 1000);
      }
    }
    fc->timeout_us = fc->o.timeout_ms * 1000;
  }
  if (fc->o.csv != NULL) {
    fc->csv = fopen(fc->o.csv, "w");
    if (fc->csv == NULL) {
      (void)fprintf(stderr, "aarvis-rx-fc: %s: %s\n", fc->o.csv, strerror(errno));
      return 1;
    }
    (void)fprintf(fc->csv, "kind,rt_s,fc_us,valid,e2e,state,sync,time_valid,sample_age_us,age_us,x_mm,"
                     "y_mm,z_mm,filter_resets,icd_version\n");
  }
  const int fd = open_socket(fc->o.iface);
  if (fd < 0) return 1;
  (void)signal(SIGINT, on_signal);
  (void)signal(SIGTERM, on_signal);

  const int64_t start = clock_ns(CLOCK_MONOTONIC);
  const int64_t end = fc->o.duration_s > 0.0 ? start + (int64_t)(fc->o.duration_s * 1e9) : INT64_MAX;
  const int64_t sync_period = fc->o.sync_hz > 0.0 ? (int64_t)(1e9 / fc->o.sync_hz) : 0;
  const int64_t tick_period = fc->o.tick_ms * 1000000LL;
  int64_t next_sync = start, next_tick = start + tick_period;
  printf("aarvis-rx-fc: on %s, base 0x%03X, timeout %lld ms\n", fc->o.iface,
         (unsigned)fc->o.base_id, (long long)(fc->timeout_us / 1000));
  (void)fflush(stdout);
  while (!g_stop) {
    int64_t now = clock_ns(CLOCK_MONOTONIC);
    if (now >= end) break;
    int64_t next = next_tick < end ? next_tick : end;
    if (sync_period > 0 && next_sync < next) next = next_sync;
    struct pollfd p = {fd, POLLIN, 0};
    const int64_t wait_ms = next > now ? (next - now + 999999) / 1000000 : 0;
    if (poll(&p, 1, (int)wait_ms) > 0 && (p.revents & POLLIN) != 0) receive(fc, fd);
    now = clock_ns(CLOCK_MONOTONIC);
    if (sync_period > 0 && now >= next_sync) {
      send_sync(fc, fd);
      next_sync += sync_period;
      if (next_sync <= now) next_sync = now + sync_period; /* behind: no burst */
    }
    if (now >= next_tick) {
      row(fc, "tick", clock_ns(CLOCK_REALTIME), fc_us(fc, now));
      next_tick += tick_period;
      if (next_tick <= now) next_tick = now + tick_period;
    }
  }
  close(fd);
  if (fc->csv != NULL && fclose(fc->csv) != 0) {
    (void)fprintf(stderr, "aarvis-rx-fc: %s: write failed\n", fc->o.csv);
    print_summary(fc);
    return 1;
  }
  print_summary(fc);
  return 0;
}
