/* insn_count_plugin: a qemu TCG plugin (user mode) that counts the guest
 * instructions executed and snapshots the count each time the guest enters
 * its marker function (budget_count's aarvis_budget_mark).
 *
 *   qemu-aarch64 -plugin ./libinsn_count.so,mark=0xADDR,out=FILE prog args
 *
 * FILE gets "mark K COUNT" per entry of the marker (COUNT: instructions
 * executed since the start, the marker's own TB included) and "total COUNT".
 *
 * How it counts: at translation, every translation block (TB) gets an inline
 * add of its instruction count to one 64-bit counter (qemu emits the add in
 * the TB's code: no callback per TB), and the TB that starts at the marker's
 * address also gets a callback that records the counter. A TB is counted
 * whole when it is entered; only a fault in the middle of a TB would count
 * its tail without executing it (the programs measured take no faults).
 * Single vCPU: the measured programs run one thread.
 *
 * Debian 12 ships no qemu-plugin.h (dpkg -S qemu-plugin.h finds nothing), so
 * the few declarations this file needs are written here from the documented
 * plugin API of QEMU 7.2 (docs/devel/tcg-plugins.rst, API version 1); the
 * names are the API's, the types are declared as this file uses them.
 * Host code (a shared object loaded by qemu), built with the host compiler. */
#include <inttypes.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* --- the plugin API, as far as used (QEMU 7.2, API version 1) --- */
typedef uint64_t plugin_id;     /* qemu_plugin_id_t */
struct qemu_plugin_tb;          /* opaque */
struct qemu_info;               /* qemu_info_t: not read here */
enum cb_flags { CB_NO_REGS = 0 };    /* enum qemu_plugin_cb_flags */
enum inline_op { INLINE_ADD_U64 = 0 }; /* enum qemu_plugin_op */

typedef void (*tb_trans_cb)(plugin_id id, struct qemu_plugin_tb *tb);
typedef void (*vcpu_udata_cb)(unsigned int vcpu_index, void *userdata);
typedef void (*udata_cb)(plugin_id id, void *userdata);

void qemu_plugin_register_vcpu_tb_trans_cb(plugin_id id, tb_trans_cb cb);
void qemu_plugin_register_vcpu_tb_exec_cb(struct qemu_plugin_tb *tb, vcpu_udata_cb cb,
                                          enum cb_flags flags, void *userdata);
void qemu_plugin_register_vcpu_tb_exec_inline(struct qemu_plugin_tb *tb, enum inline_op op,
                                              void *ptr, uint64_t imm);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
uint64_t qemu_plugin_tb_vaddr(const struct qemu_plugin_tb *tb);
void qemu_plugin_register_atexit_cb(plugin_id id, udata_cb cb, void *userdata);

/* The loader reads this to check the API version the plugin was written for. */
__attribute__((visibility("default"))) int qemu_plugin_version = 1;

/* --- the counter --- */
#define MAX_MARKS 65536
static uint64_t g_count;
static uint64_t g_mark_addr;
static uint64_t g_marks[MAX_MARKS];
static unsigned g_nmarks;
static unsigned g_lost_marks;
static char g_out[4096];

static void on_mark(unsigned int vcpu_index, void *userdata) {
  (void)vcpu_index;
  (void)userdata;
  if (g_nmarks < MAX_MARKS) {
    g_marks[g_nmarks++] = g_count;
  } else {
    ++g_lost_marks;
  }
}

static void on_translate(plugin_id id, struct qemu_plugin_tb *tb) {
  (void)id;
  qemu_plugin_register_vcpu_tb_exec_inline(tb, INLINE_ADD_U64, &g_count,
                                           (uint64_t)qemu_plugin_tb_n_insns(tb));
  if (g_mark_addr != 0 && qemu_plugin_tb_vaddr(tb) == g_mark_addr) {
    qemu_plugin_register_vcpu_tb_exec_cb(tb, on_mark, CB_NO_REGS, NULL);
  }
}

static void on_exit(plugin_id id, void *userdata) {
  (void)id;
  (void)userdata;
  FILE *f = g_out[0] != '\0' ? fopen(g_out, "w") : stderr;
  if (f == NULL) {
    fprintf(stderr, "insn_count_plugin: cannot write %s\n", g_out);
    return;
  }
  for (unsigned k = 0; k < g_nmarks; ++k) {
    fprintf(f, "mark %u %" PRIu64 "\n", k + 1, g_marks[k]);
  }
  if (g_lost_marks != 0) fprintf(f, "lost_marks %u\n", g_lost_marks);
  fprintf(f, "total %" PRIu64 "\n", g_count);
  if (f != stderr) fclose(f);
}

__attribute__((visibility("default"))) int qemu_plugin_install(plugin_id id,
                                                               const struct qemu_info *info,
                                                               int argc, char **argv) {
  (void)info;
  for (int i = 0; i < argc; ++i) {
    if (strncmp(argv[i], "mark=", 5) == 0) {
      char *end = NULL;
      g_mark_addr = strtoull(argv[i] + 5, &end, 0);
      if (end == argv[i] + 5 || *end != '\0') {
        fprintf(stderr, "insn_count_plugin: mark=%s is not an address\n", argv[i] + 5);
        return -1;
      }
    } else if (strncmp(argv[i], "out=", 4) == 0) {
      if (strlen(argv[i] + 4) >= sizeof g_out) {
        fprintf(stderr, "insn_count_plugin: out= path too long\n");
        return -1;
      }
      strcpy(g_out, argv[i] + 4);
    } else {
      fprintf(stderr, "insn_count_plugin: unknown argument '%s' (mark=ADDR, out=FILE)\n", argv[i]);
      return -1;
    }
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
  qemu_plugin_register_atexit_cb(id, on_exit, NULL);
  return 0;
}
