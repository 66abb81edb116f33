/*
 * pampc_insn_count: a qemu-user TCG plugin that counts the guest instructions a program
 * executes, for toolchain/timing/instructions-armhf.sh (instructions per RTI phase of the
 * armhf pampc-timing under qemu-arm, where valgrind cannot run).
 *
 *   qemu-arm -plugin build/.../libpampc_insn_count.so -d plugin -D count.log ./pampc-timing ...
 *   -> count.log holds one line "pampc_insn_count: guest_instructions=<N>" at exit.
 *
 * How: every translated block (TB) gets an inline "add n_insns" on one 64-bit counter,
 * executed each time the block runs. That is exact for blocks that run to their end; a block
 * left early by a fault/signal would be over-counted (pampc-timing takes none). Single vCPU:
 * the inline add is not atomic, so a multi-threaded guest would lose counts (run
 * pampc-timing with --load 0, its only thread).
 *
 * Debian's qemu-user 7.2 supports -plugin but ships no qemu-plugin.h, so the few parts of the
 * plugin API used here are declared below by hand. They follow the documented API of QEMU 7.2
 * (include/qemu/qemu-plugin.h, plugin API version 1; unchanged in these parts since 4.2 apart
 * from the qemu_plugin_version export, required since 5.2/6.0). Only what we use is declared;
 * qemu_info_t is never dereferenced past its first member, so its tail does not matter.
 */
#include <inttypes.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define PAMPC_QEMU_PLUGIN_EXPORT __attribute__((visibility("default")))

/* ---- QEMU 7.2 plugin API, the parts this plugin uses (qemu-plugin.h, API version 1) ---- */
typedef uint64_t qemu_plugin_id_t;
typedef struct qemu_info_t {
  const char *target_name; /* e.g. "arm"; the rest of the struct is not used here */
} qemu_info_t;
struct qemu_plugin_tb; /* opaque */
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);
void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
void qemu_plugin_register_vcpu_tb_exec_inline(struct qemu_plugin_tb *tb, enum qemu_plugin_op op,
                                              void *ptr, uint64_t imm);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb,
                                    void *userdata);
void qemu_plugin_outs(const char *string);
/* ---- end of the declared API ---- */

/* The API version this plugin was written against; qemu refuses versions it does not know. */
PAMPC_QEMU_PLUGIN_EXPORT int qemu_plugin_version = 1;

static uint64_t guest_instructions; /* incremented by generated code, read at exit */

static void on_tb_translated(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
  (void)id;
  qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &guest_instructions,
                                           (uint64_t)qemu_plugin_tb_n_insns(tb));
}

static void plugin_at_exit(qemu_plugin_id_t id, void *userdata) {
  (void)id;
  (void)userdata;
  char line[96];
  snprintf(line, sizeof line, "pampc_insn_count: guest_instructions=%" PRIu64 "\n",
           guest_instructions);
  qemu_plugin_outs(line);
}

PAMPC_QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info,
                                                 int argc, char **argv) {
  (void)argv;
  if (argc != 0) {
    qemu_plugin_outs("pampc_insn_count: takes no arguments\n");
    return -1;
  }
  char line[96];
  snprintf(line, sizeof line, "pampc_insn_count: target %s\n",
           (info && info->target_name) ? info->target_name : "?");
  qemu_plugin_outs(line);
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_tb_translated);
  qemu_plugin_register_atexit_cb(id, plugin_at_exit, NULL);
  return 0;
}
