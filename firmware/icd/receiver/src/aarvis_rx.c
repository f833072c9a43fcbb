/* aarvis_rx: see aarvis/icd/aarvis_rx.h and docs/icd.md ("The receiver library"). */
#include "aarvis/icd/aarvis_rx.h"

/* Signal indices: the order of aarvis_rx_signals (designated initialisers
 * below keep the two in step). */
enum {
  S_POS_CRC, S_POS_COUNTER, S_POS_STATE, S_POS_VALID, S_POS_X, S_POS_Y, S_POS_Z,
  S_Q_CRC, S_Q_COUNTER, S_Q_SX, S_Q_SY, S_Q_SZ,
  S_C_CRC, S_C_COUNTER, S_C_FMAE, S_C_FJUMP, S_C_FIN, S_C_MAE, S_C_JXY, S_C_JW, S_C_IN, S_C_LAT,
  S_R_CRC, S_R_COUNTER, S_R_SOURCE, S_R_VALID, S_R_X, S_R_Y, S_R_Z,
  S_A_CRC, S_A_COUNTER, S_A_TRACK, S_A_CAM, S_A_STALE, S_A_COVR, S_A_CAN, S_A_CMD, S_A_PIPE,
  S_A_SLIP, S_A_SLIPS, S_A_DROPPED, S_A_CYCLE,
  S_B_CRC, S_B_COUNTER, S_B_CANERR, S_B_ACC, S_B_REJ,
  S_SC_CRC, S_SC_COUNTER, S_SC_MAJOR, S_SC_MINOR, S_SC_PATCH, S_SC_UPTIME,
  S_CMD_CRC, S_CMD_COUNTER, S_CMD_CODE,
  S_I_CRC, S_I_COUNTER, S_I_PLX, S_I_PLY, S_I_PLZ, S_I_REASONS,
  S_V_CRC, S_V_COUNTER, S_V_VALID, S_V_X, S_V_Y, S_V_Z, S_V_SX, S_V_SY, S_V_SZ,
  S_T_CRC, S_T_COUNTER, S_T_SYNC, S_T_TIME, S_T_RESETS, S_T_MODE, S_T_VERSION,
  S_N_CRC, S_N_COUNTER, S_N_HEALTH, S_N_ID, S_N_MODE, S_N_UPTIME,
  S_TS_CRC, S_TS_COUNTER, S_TS_PREV,
  S_COUNT
};

#define E2E(m, crc, ctr) [crc] = {"CRC", m, 0, 8, 0, 1, 1, 0, 255}, \
                         [ctr] = {"Counter", m, 8, 4, 0, 1, 1, 0, 15}
#define BIT(m, name, at) {name, m, at, 1, 0, 1, 1, 0, 1}
#define MM(m, name, at) {name, m, at, 16, 1, 1, 1000, -32768, 32767}

const aarvis_rx_signal_t aarvis_rx_signals[S_COUNT] = {
    E2E(AARVIS_RX_DROGUE_POS, S_POS_CRC, S_POS_COUNTER),
    [S_POS_STATE] = {"State", AARVIS_RX_DROGUE_POS, 12, 3, 0, 1, 1, 0, 4},
    [S_POS_VALID] = BIT(AARVIS_RX_DROGUE_POS, "Valid", 15),
    [S_POS_X] = MM(AARVIS_RX_DROGUE_POS, "X", 16),
    [S_POS_Y] = MM(AARVIS_RX_DROGUE_POS, "Y", 32),
    [S_POS_Z] = MM(AARVIS_RX_DROGUE_POS, "Z", 48),
    E2E(AARVIS_RX_DROGUE_QUALITY, S_Q_CRC, S_Q_COUNTER),
    [S_Q_SX] = {"SigmaX", AARVIS_RX_DROGUE_QUALITY, 16, 16, 0, 1, 1000, 0, 65535},
    [S_Q_SY] = {"SigmaY", AARVIS_RX_DROGUE_QUALITY, 32, 16, 0, 1, 1000, 0, 65535},
    [S_Q_SZ] = {"SigmaZ", AARVIS_RX_DROGUE_QUALITY, 48, 16, 0, 1, 1000, 0, 65535},
    E2E(AARVIS_RX_DROGUE_CRITERIA, S_C_CRC, S_C_COUNTER),
    [S_C_FMAE] = BIT(AARVIS_RX_DROGUE_CRITERIA, "FiredMae", 12),
    [S_C_FJUMP] = BIT(AARVIS_RX_DROGUE_CRITERIA, "FiredJump", 13),
    [S_C_FIN] = BIT(AARVIS_RX_DROGUE_CRITERIA, "FiredInImage", 14),
    [S_C_MAE] = {"MaeCoarse", AARVIS_RX_DROGUE_CRITERIA, 16, 8, 0, 1, 2, 0, 255},
    [S_C_JXY] = {"RoiJumpXY", AARVIS_RX_DROGUE_CRITERIA, 24, 8, 0, 1, 10, 0, 255},
    [S_C_JW] = {"RoiJumpW", AARVIS_RX_DROGUE_CRITERIA, 32, 8, 0, 1, 10, 0, 255},
    [S_C_IN] = {"InImage", AARVIS_RX_DROGUE_CRITERIA, 40, 8, 0, 1, 2, 0, 200},
    [S_C_LAT] = {"Latency", AARVIS_RX_DROGUE_CRITERIA, 48, 16, 0, 1, 100, 0, 65535},
    E2E(AARVIS_RX_DROGUE_RAW, S_R_CRC, S_R_COUNTER),
    [S_R_SOURCE] = {"Source", AARVIS_RX_DROGUE_RAW, 12, 3, 0, 1, 1, 0, 2},
    [S_R_VALID] = BIT(AARVIS_RX_DROGUE_RAW, "Valid", 15),
    [S_R_X] = MM(AARVIS_RX_DROGUE_RAW, "X", 16),
    [S_R_Y] = MM(AARVIS_RX_DROGUE_RAW, "Y", 32),
    [S_R_Z] = MM(AARVIS_RX_DROGUE_RAW, "Z", 48),
    E2E(AARVIS_RX_STATUS_A, S_A_CRC, S_A_COUNTER),
    [S_A_TRACK] = BIT(AARVIS_RX_STATUS_A, "TrackingEnabled", 12),
    [S_A_CAM] = BIT(AARVIS_RX_STATUS_A, "CameraFault", 16),
    [S_A_STALE] = BIT(AARVIS_RX_STATUS_A, "FrameStale", 17),
    [S_A_COVR] = BIT(AARVIS_RX_STATUS_A, "CycleOverrun", 18),
    [S_A_CAN] = BIT(AARVIS_RX_STATUS_A, "CanDegraded", 19),
    [S_A_CMD] = BIT(AARVIS_RX_STATUS_A, "CommandReject", 20),
    [S_A_PIPE] = BIT(AARVIS_RX_STATUS_A, "PipelineFault", 21),
    [S_A_SLIP] = BIT(AARVIS_RX_STATUS_A, "TimingSlip", 22),
    [S_A_SLIPS] = {"TimingSlips", AARVIS_RX_STATUS_A, 24, 16, 0, 1, 1, 0, 65535},
    [S_A_DROPPED] = {"DroppedFrames", AARVIS_RX_STATUS_A, 40, 16, 0, 1, 1, 0, 65535},
    [S_A_CYCLE] = {"CycleTimeMax", AARVIS_RX_STATUS_A, 56, 8, 0, 1, 10, 0, 255},
    E2E(AARVIS_RX_STATUS_B, S_B_CRC, S_B_COUNTER),
    [S_B_CANERR] = {"CanErrors", AARVIS_RX_STATUS_B, 16, 16, 0, 1, 1, 0, 65535},
    [S_B_ACC] = {"CommandsAccepted", AARVIS_RX_STATUS_B, 32, 16, 0, 1, 1, 0, 65535},
    [S_B_REJ] = {"CommandsRejected", AARVIS_RX_STATUS_B, 48, 16, 0, 1, 1, 0, 65535},
    E2E(AARVIS_RX_STATUS_C, S_SC_CRC, S_SC_COUNTER),
    [S_SC_MAJOR] = {"VersionMajor", AARVIS_RX_STATUS_C, 16, 8, 0, 1, 1, 0, 255},
    [S_SC_MINOR] = {"VersionMinor", AARVIS_RX_STATUS_C, 24, 8, 0, 1, 1, 0, 255},
    [S_SC_PATCH] = {"VersionPatch", AARVIS_RX_STATUS_C, 32, 8, 0, 1, 1, 0, 255},
    [S_SC_UPTIME] = {"Uptime", AARVIS_RX_STATUS_C, 40, 24, 0, 1, 1, 0, 16777215},
    E2E(AARVIS_RX_COMMAND, S_CMD_CRC, S_CMD_COUNTER),
    [S_CMD_CODE] = {"Command", AARVIS_RX_COMMAND, 16, 8, 0, 1, 1, 1, 5},
    E2E(AARVIS_RX_DROGUE_INTEGRITY, S_I_CRC, S_I_COUNTER),
    [S_I_PLX] = {"PlX", AARVIS_RX_DROGUE_INTEGRITY, 16, 12, 0, 1, 100, 0, 4095},
    [S_I_PLY] = {"PlY", AARVIS_RX_DROGUE_INTEGRITY, 28, 12, 0, 1, 100, 0, 4095},
    [S_I_PLZ] = {"PlZ", AARVIS_RX_DROGUE_INTEGRITY, 40, 12, 0, 1, 100, 0, 4095},
    [S_I_REASONS] = {"Reasons", AARVIS_RX_DROGUE_INTEGRITY, 52, 12, 0, 1, 1, 0, 1023},
    E2E(AARVIS_RX_DROGUE_VEL, S_V_CRC, S_V_COUNTER),
    [S_V_VALID] = BIT(AARVIS_RX_DROGUE_VEL, "VelValid", 12),
    [S_V_X] = {"VX", AARVIS_RX_DROGUE_VEL, 13, 11, 1, 1, 100, -1024, 1023},
    [S_V_Y] = {"VY", AARVIS_RX_DROGUE_VEL, 24, 11, 1, 1, 100, -1024, 1023},
    [S_V_Z] = {"VZ", AARVIS_RX_DROGUE_VEL, 35, 11, 1, 1, 100, -1024, 1023},
    [S_V_SX] = {"SigmaVX", AARVIS_RX_DROGUE_VEL, 46, 6, 0, 1, 50, 0, 63},
    [S_V_SY] = {"SigmaVY", AARVIS_RX_DROGUE_VEL, 52, 6, 0, 1, 50, 0, 63},
    [S_V_SZ] = {"SigmaVZ", AARVIS_RX_DROGUE_VEL, 58, 6, 0, 1, 50, 0, 63},
    E2E(AARVIS_RX_DROGUE_TIME, S_T_CRC, S_T_COUNTER),
    [S_T_SYNC] = {"TimeSync", AARVIS_RX_DROGUE_TIME, 12, 2, 0, 1, 1, 0, 2},
    [S_T_TIME] = {"SampleTime", AARVIS_RX_DROGUE_TIME, 16, 32, 0, 1, 1, 0, 4294967295LL},
    [S_T_RESETS] = {"FilterResets", AARVIS_RX_DROGUE_TIME, 48, 8, 0, 1, 1, 0, 255},
    [S_T_MODE] = {"Mode", AARVIS_RX_DROGUE_TIME, 56, 4, 0, 1, 1, 0, 2},
    [S_T_VERSION] = {"IcdVersion", AARVIS_RX_DROGUE_TIME, 60, 4, 0, 1, 1, 0, 15},
    E2E(AARVIS_RX_NODE_STATUS, S_N_CRC, S_N_COUNTER),
    [S_N_HEALTH] = {"Health", AARVIS_RX_NODE_STATUS, 12, 2, 0, 1, 1, 0, 3},
    [S_N_ID] = {"NodeId", AARVIS_RX_NODE_STATUS, 16, 7, 0, 1, 1, 0, 127},
    [S_N_MODE] = {"Mode", AARVIS_RX_NODE_STATUS, 24, 3, 0, 1, 1, 0, 2},
    [S_N_UPTIME] = {"Uptime", AARVIS_RX_NODE_STATUS, 32, 32, 0, 1, 1, 0, 4294967295LL},
    E2E(AARVIS_RX_TIME_SYNC, S_TS_CRC, S_TS_COUNTER),
    [S_TS_PREV] = {"PreviousTxTime", AARVIS_RX_TIME_SYNC, 16, 48, 0, 1, 1, 0, 281474976710655LL},
};
const uint8_t aarvis_rx_signal_count = S_COUNT;

const aarvis_rx_message_info_t aarvis_rx_messages[AARVIS_RX_MESSAGE_COUNT] = {
    {"DROGUE_POS", 0xA1, S_POS_CRC, S_Q_CRC - S_POS_CRC},
    {"DROGUE_QUALITY", 0xA2, S_Q_CRC, S_C_CRC - S_Q_CRC},
    {"DROGUE_CRITERIA", 0xA3, S_C_CRC, S_R_CRC - S_C_CRC},
    {"DROGUE_RAW", 0xA4, S_R_CRC, S_A_CRC - S_R_CRC},
    {"STATUS_A", 0xB1, S_A_CRC, S_B_CRC - S_A_CRC},
    {"STATUS_B", 0xB2, S_B_CRC, S_SC_CRC - S_B_CRC},
    {"STATUS_C", 0xB3, S_SC_CRC, S_CMD_CRC - S_SC_CRC},
    {"COMMAND", 0xC1, S_CMD_CRC, S_I_CRC - S_CMD_CRC},
    {"DROGUE_INTEGRITY", 0xA5, S_I_CRC, S_V_CRC - S_I_CRC},
    {"DROGUE_VEL", 0xA6, S_V_CRC, S_T_CRC - S_V_CRC},
    {"DROGUE_TIME", 0xA7, S_T_CRC, S_N_CRC - S_T_CRC},
    {"NODE_STATUS", 0xB4, S_N_CRC, S_TS_CRC - S_N_CRC},
    {"TIME_SYNC", 0xC2, S_TS_CRC, S_COUNT - S_TS_CRC},
};

static const char* const kStatusNames[AARVIS_RX_STATUS_COUNT] = {
    "OK", "OK_SOME_LOST", "INITIAL", "SYNC", "REPEATED", "WRONG_SEQUENCE", "WRONG_CRC",
    "WRONG_DATA_ID", "WRONG_LENGTH", "BAD_VALUE", "NOT_ICD", "NO_NEW_DATA"};

const char* aarvis_rx_status_name(aarvis_rx_status_t status) {
  return (unsigned)status < (unsigned)AARVIS_RX_STATUS_COUNT ? kStatusNames[status] : "?";
}

int aarvis_rx_accepted(aarvis_rx_status_t status) {
  return status == AARVIS_RX_OK || status == AARVIS_RX_OK_SOME_LOST || status == AARVIS_RX_INITIAL;
}

/* ---- CRC ------------------------------------------------------------------ */
static uint8_t crc_step(uint8_t crc, uint8_t byte) {
  crc = (uint8_t)(crc ^ byte);
  for (int b = 0; b < 8; ++b) {
    crc = (uint8_t)((crc & 0x80u) != 0u ? (uint8_t)(crc << 1) ^ 0x2Fu : (uint8_t)(crc << 1));
  }
  return crc;
}

uint8_t aarvis_rx_crc8h2f(const uint8_t* bytes, uint8_t size) {
  uint8_t crc = 0xFFu;
  for (uint8_t i = 0; i < size; ++i) crc = crc_step(crc, bytes[i]);
  return (uint8_t)(crc ^ 0xFFu);
}

uint8_t aarvis_rx_e2e_crc(const uint8_t data[8], uint8_t data_id) {
  uint8_t crc = 0xFFu;
  for (int i = 1; i < 8; ++i) crc = crc_step(crc, data[i]);
  crc = crc_step(crc, data_id);
  return (uint8_t)(crc ^ 0xFFu);
}

/* ---- signals -------------------------------------------------------------- */
static uint64_t payload(const uint8_t data[8]) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | data[i];
  return v;
}

int64_t aarvis_rx_signal_raw(const uint8_t data[8], uint8_t index) {
  if (index >= S_COUNT) return 0;
  const aarvis_rx_signal_t* s = &aarvis_rx_signals[index];
  const uint64_t r = (payload(data) >> s->start_bit) & ((1ull << s->length) - 1u);
  if (s->is_signed != 0u && ((r >> (s->length - 1u)) & 1u) != 0u) {
    return (int64_t)r - ((int64_t)1 << s->length);
  }
  return (int64_t)r;
}

/* Every signal within its raw range, every bit outside the signals 0. */
static aarvis_rx_status_t check_values(const uint8_t data[8], uint8_t message) {
  const aarvis_rx_message_info_t* m = &aarvis_rx_messages[message];
  uint64_t covered = 0;
  for (int i = m->first_signal; i < m->first_signal + m->signal_count; ++i) {
    const aarvis_rx_signal_t* s = &aarvis_rx_signals[i];
    const int64_t raw = aarvis_rx_signal_raw(data, (uint8_t)i);
    if (raw < s->raw_min || raw > s->raw_max) return AARVIS_RX_BAD_VALUE;
    covered |= ((1ull << s->length) - 1u) << s->start_bit;
  }
  return (payload(data) & ~covered) != 0u ? AARVIS_RX_BAD_VALUE : AARVIS_RX_OK;
}

#define RAW(index) ((int32_t)aarvis_rx_signal_raw(data, (uint8_t)(index)))
#define URAW(index) ((uint32_t)aarvis_rx_signal_raw(data, (uint8_t)(index)))

aarvis_rx_status_t aarvis_rx_decode_pos(const uint8_t data[8], aarvis_rx_pos_t* out) {
  if (check_values(data, AARVIS_RX_DROGUE_POS) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  out->state = (uint8_t)RAW(S_POS_STATE);
  out->valid = (uint8_t)RAW(S_POS_VALID);
  out->x_mm = RAW(S_POS_X);
  out->y_mm = RAW(S_POS_Y);
  out->z_mm = RAW(S_POS_Z);
  return AARVIS_RX_OK;
}

aarvis_rx_status_t aarvis_rx_decode_quality(const uint8_t data[8], aarvis_rx_quality_t* out) {
  if (check_values(data, AARVIS_RX_DROGUE_QUALITY) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  out->sigma_mm[0] = URAW(S_Q_SX);
  out->sigma_mm[1] = URAW(S_Q_SY);
  out->sigma_mm[2] = URAW(S_Q_SZ);
  return AARVIS_RX_OK;
}

aarvis_rx_status_t aarvis_rx_decode_criteria(const uint8_t data[8], aarvis_rx_criteria_t* out) {
  if (check_values(data, AARVIS_RX_DROGUE_CRITERIA) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  out->fired_mae = (uint8_t)RAW(S_C_FMAE);
  out->fired_jump = (uint8_t)RAW(S_C_FJUMP);
  out->fired_in_image = (uint8_t)RAW(S_C_FIN);
  out->mae_half_grey = URAW(S_C_MAE);
  out->jump_xy_dpx = URAW(S_C_JXY);
  out->jump_w_dpx = URAW(S_C_JW);
  out->in_image_half_pct = URAW(S_C_IN);
  out->latency_10us = URAW(S_C_LAT);
  return AARVIS_RX_OK;
}

aarvis_rx_status_t aarvis_rx_decode_raw(const uint8_t data[8], aarvis_rx_raw_t* out) {
  if (check_values(data, AARVIS_RX_DROGUE_RAW) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  out->source = (uint8_t)RAW(S_R_SOURCE);
  out->valid = (uint8_t)RAW(S_R_VALID);
  out->x_mm = RAW(S_R_X);
  out->y_mm = RAW(S_R_Y);
  out->z_mm = RAW(S_R_Z);
  return AARVIS_RX_OK;
}

aarvis_rx_status_t aarvis_rx_decode_integrity(const uint8_t data[8], aarvis_rx_integrity_t* out) {
  if (check_values(data, AARVIS_RX_DROGUE_INTEGRITY) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  out->pl_cm[0] = URAW(S_I_PLX);
  out->pl_cm[1] = URAW(S_I_PLY);
  out->pl_cm[2] = URAW(S_I_PLZ);
  out->reasons = URAW(S_I_REASONS);
  return AARVIS_RX_OK;
}

aarvis_rx_status_t aarvis_rx_decode_status_a(const uint8_t data[8], aarvis_rx_status_a_t* out) {
  if (check_values(data, AARVIS_RX_STATUS_A) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  out->tracking_enabled = (uint8_t)RAW(S_A_TRACK);
  out->health = data[2];
  out->timing_slips = URAW(S_A_SLIPS);
  out->dropped_frames = URAW(S_A_DROPPED);
  out->cycle_time_max_100us = URAW(S_A_CYCLE);
  return AARVIS_RX_OK;
}

aarvis_rx_status_t aarvis_rx_decode_status_b(const uint8_t data[8], aarvis_rx_status_b_t* out) {
  if (check_values(data, AARVIS_RX_STATUS_B) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  out->can_errors = URAW(S_B_CANERR);
  out->commands_accepted = URAW(S_B_ACC);
  out->commands_rejected = URAW(S_B_REJ);
  return AARVIS_RX_OK;
}

aarvis_rx_status_t aarvis_rx_decode_status_c(const uint8_t data[8], aarvis_rx_status_c_t* out) {
  if (check_values(data, AARVIS_RX_STATUS_C) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  out->version[0] = (uint8_t)RAW(S_SC_MAJOR);
  out->version[1] = (uint8_t)RAW(S_SC_MINOR);
  out->version[2] = (uint8_t)RAW(S_SC_PATCH);
  out->uptime_s = URAW(S_SC_UPTIME);
  return AARVIS_RX_OK;
}

aarvis_rx_status_t aarvis_rx_decode_command(const uint8_t data[8], uint8_t* code) {
  if (check_values(data, AARVIS_RX_COMMAND) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  *code = (uint8_t)RAW(S_CMD_CODE);
  return AARVIS_RX_OK;
}

aarvis_rx_status_t aarvis_rx_decode_vel(const uint8_t data[8], aarvis_rx_vel_t* out) {
  if (check_values(data, AARVIS_RX_DROGUE_VEL) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  out->valid = (uint8_t)RAW(S_V_VALID);
  out->v_cms[0] = RAW(S_V_X);
  out->v_cms[1] = RAW(S_V_Y);
  out->v_cms[2] = RAW(S_V_Z);
  out->sigma_v_raw[0] = URAW(S_V_SX);
  out->sigma_v_raw[1] = URAW(S_V_SY);
  out->sigma_v_raw[2] = URAW(S_V_SZ);
  return AARVIS_RX_OK;
}

aarvis_rx_status_t aarvis_rx_decode_time(const uint8_t data[8], aarvis_rx_time_t* out) {
  if (check_values(data, AARVIS_RX_DROGUE_TIME) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  out->sync = (uint8_t)RAW(S_T_SYNC);
  out->sample_time_us = (uint32_t)aarvis_rx_signal_raw(data, S_T_TIME);
  out->filter_resets = (uint8_t)RAW(S_T_RESETS);
  out->mode = (uint8_t)RAW(S_T_MODE);
  out->icd_version = (uint8_t)RAW(S_T_VERSION);
  return AARVIS_RX_OK;
}

aarvis_rx_status_t aarvis_rx_decode_node(const uint8_t data[8], aarvis_rx_node_t* out) {
  if (check_values(data, AARVIS_RX_NODE_STATUS) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  out->health = (uint8_t)RAW(S_N_HEALTH);
  out->node_id = (uint8_t)RAW(S_N_ID);
  out->mode = (uint8_t)RAW(S_N_MODE);
  out->uptime_s = (uint32_t)aarvis_rx_signal_raw(data, S_N_UPTIME);
  return AARVIS_RX_OK;
}

aarvis_rx_status_t aarvis_rx_decode_time_sync(const uint8_t data[8], uint64_t* previous_tx_us) {
  if (check_values(data, AARVIS_RX_TIME_SYNC) != AARVIS_RX_OK) return AARVIS_RX_BAD_VALUE;
  *previous_tx_us = (uint64_t)aarvis_rx_signal_raw(data, S_TS_PREV);
  return AARVIS_RX_OK;
}

void aarvis_rx_encode_time_sync(uint64_t previous_tx_us, uint8_t counter, uint8_t data[8]) {
  data[0] = 0;
  data[1] = (uint8_t)(counter & 0x0Fu);
  for (int i = 2; i < 8; ++i) data[i] = (uint8_t)(previous_tx_us >> (8 * (i - 2)));
  data[0] = aarvis_rx_e2e_crc(data, aarvis_rx_messages[AARVIS_RX_TIME_SYNC].data_id);
}

int aarvis_rx_encode_command(uint8_t code, uint8_t counter, uint8_t data[8]) {
  if (code < 1u || code > 5u) return 0;
  for (int i = 0; i < 8; ++i) data[i] = 0;
  data[1] = (uint8_t)(counter & 0x0Fu);
  data[2] = code;
  data[0] = aarvis_rx_e2e_crc(data, aarvis_rx_messages[AARVIS_RX_COMMAND].data_id);
  return 1;
}

/* ---- E2E Profile 2 receiver ------------------------------------------------ */
int aarvis_rx_init(aarvis_rx_t* rx, uint32_t base_id) {
  static const aarvis_rx_t kZero; /* copied from, not built on the stack */
  if (base_id + AARVIS_RX_MESSAGE_COUNT - 1u > 0x7FFu) return 0;
  *rx = kZero;
  rx->base_id = base_id;
  for (int m = 0; m < AARVIS_RX_MESSAGE_COUNT; ++m) {
    const int status = m == AARVIS_RX_STATUS_A || m == AARVIS_RX_STATUS_B ||
                       m == AARVIS_RX_STATUS_C || m == AARVIS_RX_NODE_STATUS ||
                       m == AARVIS_RX_TIME_SYNC;
    rx->config[m].max_delta_counter_init = 3;
    rx->config[m].sync_counter_init = 2;
    rx->config[m].max_no_new_or_repeated = 3;
    rx->config[m].timeout_us = status ? 600000u : 50000u;
    rx->e2e[m].waiting_first = 1;
    rx->e2e[m].max_delta_counter = 3;
  }
  rx->pos_accepted = AARVIS_RX_NO_NEW_DATA;
  rx->pos_refused = AARVIS_RX_NO_NEW_DATA;
  return 1;
}

/* E2E_P02Check for one frame with a good CRC, AUTOSAR's rules: the window
 * max_delta_counter widens by one per check that accepts nothing and is
 * reset on acceptance; a jump beyond it is WRONG_SEQUENCE and re-references
 * the counter; the next sync_counter_init in-sequence frames are SYNC, as
 * after more than max_no_new_or_repeated repeats in a row. A silence longer
 * than the timeout restarts at INITIAL: a 4-bit counter cannot say how many
 * frames a long gap held (the silence counts from the last frame with a
 * good CRC, accepted or not). */
static aarvis_rx_status_t e2e_check(const aarvis_rx_e2e_config_t* c, aarvis_rx_e2e_state_t* s,
                                    aarvis_rx_counts_t* n, uint8_t counter, int64_t now_us) {
  const int64_t since_good = now_us - s->last_good_us;
  s->last_good_us = now_us;
  if (s->waiting_first == 0u && since_good > (int64_t)c->timeout_us) s->waiting_first = 1;
  if (s->waiting_first != 0u) {
    s->waiting_first = 0;
    s->max_delta_counter = c->max_delta_counter_init;
    s->last_counter = counter;
    s->sync_counter = 0;
    s->no_new_or_repeated = 0;
    ++n->initial;
    return AARVIS_RX_INITIAL;
  }
  const uint8_t delta = (uint8_t)((counter - s->last_counter) & 0x0Fu);
  if (delta == 0u) {
    if (s->no_new_or_repeated < 15u) ++s->no_new_or_repeated;
    if (s->max_delta_counter < 15u) ++s->max_delta_counter;
    ++n->repeated;
    return AARVIS_RX_REPEATED;
  }
  if (delta > s->max_delta_counter) {
    s->no_new_or_repeated = 0;
    s->sync_counter = c->sync_counter_init;
    s->last_counter = counter;
    s->max_delta_counter = c->max_delta_counter_init;
    ++n->wrong_sequence;
    return AARVIS_RX_WRONG_SEQUENCE;
  }
  s->max_delta_counter = c->max_delta_counter_init;
  s->last_counter = counter;
  if (s->no_new_or_repeated > c->max_no_new_or_repeated) s->sync_counter = c->sync_counter_init;
  s->no_new_or_repeated = 0;
  if (s->sync_counter > 0u) {
    --s->sync_counter;
    ++n->sync;
    return AARVIS_RX_SYNC;
  }
  if ((uint8_t)(delta - 1u) > s->refused) n->lost += (uint32_t)(delta - 1u - s->refused);
  return delta == 1u ? AARVIS_RX_OK : AARVIS_RX_OK_SOME_LOST;
}

static aarvis_rx_status_t decode_into(aarvis_rx_t* rx, uint8_t m, const uint8_t data[8]) {
  switch (m) {
    case AARVIS_RX_DROGUE_POS: return aarvis_rx_decode_pos(data, &rx->pos);
    case AARVIS_RX_DROGUE_QUALITY: return aarvis_rx_decode_quality(data, &rx->quality);
    case AARVIS_RX_DROGUE_CRITERIA: return aarvis_rx_decode_criteria(data, &rx->criteria);
    case AARVIS_RX_DROGUE_RAW: return aarvis_rx_decode_raw(data, &rx->raw);
    case AARVIS_RX_STATUS_A: return aarvis_rx_decode_status_a(data, &rx->status_a);
    case AARVIS_RX_STATUS_B: return aarvis_rx_decode_status_b(data, &rx->status_b);
    case AARVIS_RX_STATUS_C: return aarvis_rx_decode_status_c(data, &rx->status_c);
    case AARVIS_RX_COMMAND: return aarvis_rx_decode_command(data, &rx->command);
    case AARVIS_RX_DROGUE_VEL: return aarvis_rx_decode_vel(data, &rx->vel);
    case AARVIS_RX_DROGUE_TIME: return aarvis_rx_decode_time(data, &rx->time);
    case AARVIS_RX_NODE_STATUS: return aarvis_rx_decode_node(data, &rx->node);
    case AARVIS_RX_TIME_SYNC: return aarvis_rx_decode_time_sync(data, &rx->time_sync_prev_tx_us);
    default: return aarvis_rx_decode_integrity(data, &rx->integrity);
  }
}

aarvis_rx_status_t aarvis_rx_feed(aarvis_rx_t* rx, uint32_t can_id, int is_extended, uint8_t dlc,
                                  const uint8_t* data, int64_t now_us) {
  if (can_id < rx->base_id || can_id - rx->base_id >= AARVIS_RX_MESSAGE_COUNT) return AARVIS_RX_NOT_ICD;
  const uint8_t m = (uint8_t)(can_id - rx->base_id);
  aarvis_rx_counts_t* n = &rx->counts[m];
  aarvis_rx_e2e_state_t* s = &rx->e2e[m];
  ++n->frames;
  if (is_extended != 0 || dlc != 8u || data == 0 ||
      data[0] != aarvis_rx_e2e_crc(data, aarvis_rx_messages[m].data_id)) {
    /* A refused frame occupies a counter slot: widen the window by one. */
    if (s->max_delta_counter < 15u) ++s->max_delta_counter;
    if (s->refused < 15u) ++s->refused;
  }
  if (is_extended != 0 || dlc != 8u || data == 0) {
    ++n->wrong_length;
    return AARVIS_RX_WRONG_LENGTH;
  }
  if (data[0] != aarvis_rx_e2e_crc(data, aarvis_rx_messages[m].data_id)) {
    for (int i = 0; i < AARVIS_RX_MESSAGE_COUNT; ++i) {
      if (i != m && data[0] == aarvis_rx_e2e_crc(data, aarvis_rx_messages[i].data_id)) {
        ++n->wrong_data_id;
        return AARVIS_RX_WRONG_DATA_ID;
      }
    }
    ++n->wrong_crc;
    return AARVIS_RX_WRONG_CRC;
  }
  aarvis_rx_status_t st = e2e_check(&rx->config[m], s, n, (uint8_t)(data[1] & 0x0Fu), now_us);
  if (aarvis_rx_accepted(st) && decode_into(rx, m, data) != AARVIS_RX_OK) {
    ++n->bad_value;
    st = AARVIS_RX_BAD_VALUE;
  }
  if (!aarvis_rx_accepted(st)) {
    if (m == AARVIS_RX_DROGUE_POS) rx->pos_refused = st;
    return st;
  }
  ++n->accepted;
  s->refused = 0;
  s->have_data = 1;
  s->last_accepted_us = now_us;
  rx->counter[m] = (uint8_t)(data[1] & 0x0Fu);
  if (m == AARVIS_RX_DROGUE_POS) {
    rx->pos_new = 1;
    rx->pos_accepted = st;
  }
  return st;
}

int aarvis_rx_fresh(const aarvis_rx_t* rx, uint8_t message, int64_t now_us) {
  if (message >= AARVIS_RX_MESSAGE_COUNT) return 0;
  const aarvis_rx_e2e_state_t* s = &rx->e2e[message];
  return s->have_data != 0u && now_us - s->last_accepted_us <= (int64_t)rx->config[message].timeout_us;
}

/* Fresh, and of the same cycle as the latest DROGUE_POS. */
static int paired(const aarvis_rx_t* rx, uint8_t m, int64_t now_us) {
  return aarvis_rx_fresh(rx, m, now_us) && rx->counter[m] == rx->counter[AARVIS_RX_DROGUE_POS];
}

void aarvis_rx_get(aarvis_rx_t* rx, int64_t now_us, aarvis_rx_output_t* out) {
  const int fresh = aarvis_rx_fresh(rx, AARVIS_RX_DROGUE_POS, now_us);
  static const aarvis_rx_output_t kZero;
  *out = kZero;
  out->x_mm = rx->pos.x_mm;
  out->y_mm = rx->pos.y_mm;
  out->z_mm = rx->pos.z_mm;
  out->state = rx->pos.state;
  out->valid = (uint8_t)(fresh && rx->pos.valid != 0u &&
                         (rx->pos.state == AARVIS_RX_STATE_TRACKING ||
                          rx->pos.state == AARVIS_RX_STATE_COASTING));
  out->sigma_valid = (uint8_t)(fresh && paired(rx, AARVIS_RX_DROGUE_QUALITY, now_us));
  out->pl_valid = (uint8_t)(fresh && paired(rx, AARVIS_RX_DROGUE_INTEGRITY, now_us));
  out->latency_valid = (uint8_t)(fresh && paired(rx, AARVIS_RX_DROGUE_CRITERIA, now_us) &&
                                 rx->criteria.latency_10us != AARVIS_RX_LATENCY_NO_FRAME);
  for (int i = 0; i < 3; ++i) {
    out->sigma_mm[i] = out->sigma_valid != 0u ? rx->quality.sigma_mm[i] : 0u;
    out->pl_cm[i] = out->pl_valid != 0u ? rx->integrity.pl_cm[i] : AARVIS_RX_PL_NONE;
  }
  out->latency_10us = out->latency_valid != 0u ? rx->criteria.latency_10us : AARVIS_RX_LATENCY_NO_FRAME;
  out->vel_valid = (uint8_t)(out->valid && paired(rx, AARVIS_RX_DROGUE_VEL, now_us) &&
                             rx->vel.valid != 0u);
  for (int i = 0; i < 3; ++i) {
    out->v_cms[i] = out->vel_valid != 0u ? rx->vel.v_cms[i] : 0;
    out->sigma_v_cms[i] = out->vel_valid != 0u && rx->vel.sigma_v_raw[i] != AARVIS_RX_SIGMA_V_NONE
                              ? 2u * rx->vel.sigma_v_raw[i]
                              : AARVIS_RX_SIGMA_V_NONE_CMS;
  }
  out->time_valid = (uint8_t)(fresh && paired(rx, AARVIS_RX_DROGUE_TIME, now_us));
  out->sample_age_us = -1;
  if (out->time_valid != 0u) {
    out->sync = rx->time.sync;
    out->sample_time_us = rx->time.sample_time_us;
    out->filter_resets = rx->time.filter_resets;
    out->mode = rx->time.mode;
    if (rx->time.sync != AARVIS_RX_SYNC_NONE) {
      /* Both on the FC's clock; mod 2^32 difference, so no unwrapping needed. */
      out->sample_age_us = (int64_t)(int32_t)((uint32_t)now_us - rx->time.sample_time_us);
      if (out->sample_age_us > (int64_t)rx->config[AARVIS_RX_DROGUE_POS].timeout_us) {
        out->valid = 0;
        out->vel_valid = 0;
      }
    }
  }
  out->icd_version = rx->time.icd_version;
  out->node_ok = (uint8_t)aarvis_rx_fresh(rx, AARVIS_RX_NODE_STATUS, now_us);
  out->node_health = rx->node.health;
  out->node_id = rx->node.node_id;
  out->uptime_s = rx->node.uptime_s;
  out->health = rx->status_a.health;
  out->status_ok = (uint8_t)aarvis_rx_fresh(rx, AARVIS_RX_STATUS_A, now_us);
  out->e2e = rx->pos_new != 0u ? rx->pos_accepted : rx->pos_refused;
  rx->pos_new = 0;
  rx->pos_refused = AARVIS_RX_NO_NEW_DATA;
  out->age_us = rx->e2e[AARVIS_RX_DROGUE_POS].have_data != 0u
                    ? now_us - rx->e2e[AARVIS_RX_DROGUE_POS].last_accepted_us
                    : -1;
}
