/* aarvis_rx: the flight controller's side of the aarvis CAN ICD (docs/icd.md).
 *
 * C99, this header (include it as "aarvis/icd/aarvis_rx.h") and aarvis_rx.c,
 * nothing else: no heap, no floating
 * point, no libc (only <stdint.h>), every loop bounded by a constant. Compile both files into the FC (PX4, ArduPilot, own
 * code) and feed it every received CAN frame:
 *
 *   static aarvis_rx_t rx;
 *   aarvis_rx_init(&rx, 0x300);                        // base_id of the sensor
 *   on every frame:  aarvis_rx_feed(&rx, id, is_extended, dlc, data, now_us);
 *   every FC cycle:  aarvis_rx_get(&rx, now_us, &out); // one struct, see below
 *
 * Every frame is checked in this order: ICD ID (standard 11-bit, base + 0..8;
 * anything else is AARVIS_RX_NOT_ICD and ignored), shape (DLC 8, standard
 * ID), E2E (CRC-8H2F with the message's data ID, AUTOSAR E2E Profile 2
 * counter check), then the values (enums in range, reserved bits 0). Only a
 * frame that passes all of them updates the decoded message.
 *
 * Values are integers in the bus's units (mm, cm, 0.01 ms, ...), exactly the
 * raw fields; the AARVIS_RX_* scale macros say what one LSB is.
 */
#ifndef AARVIS_RX_H
#define AARVIS_RX_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- messages (offset from base_id) ----------------------------------- */
enum {
  AARVIS_RX_DROGUE_POS = 0,
  AARVIS_RX_DROGUE_QUALITY = 1,
  AARVIS_RX_DROGUE_CRITERIA = 2,
  AARVIS_RX_DROGUE_RAW = 3,
  AARVIS_RX_STATUS_A = 4,
  AARVIS_RX_STATUS_B = 5,
  AARVIS_RX_STATUS_C = 6,
  AARVIS_RX_COMMAND = 7,
  AARVIS_RX_DROGUE_INTEGRITY = 8,
  /* ICD v2 */
  AARVIS_RX_DROGUE_VEL = 9,
  AARVIS_RX_DROGUE_TIME = 10,
  AARVIS_RX_NODE_STATUS = 11,
  AARVIS_RX_TIME_SYNC = 12, /* FC -> aarvis */
  AARVIS_RX_MESSAGE_COUNT = 13
};
#define AARVIS_RX_ICD_VERSION 2

typedef struct {
  const char* name;   /* the DBC's message name */
  uint8_t data_id;    /* E2E data ID (never sent) */
  uint8_t first_signal; /* index into aarvis_rx_signals */
  uint8_t signal_count;
} aarvis_rx_message_info_t;

/* One signal of the ICD, as in docs/aarvis.dbc: little-endian, start bit
 * 8 * byte + bit, physical = raw * factor_num / factor_den, valid raw range
 * [raw_min, raw_max] (the DBC's [min|max] / factor). The decoders read every
 * field through this table; tests/dbc compares it with the DBC. */
typedef struct {
  const char* name;
  uint8_t message;
  uint8_t start_bit;
  uint8_t length;
  uint8_t is_signed;
  uint16_t factor_num;
  uint16_t factor_den;
  int64_t raw_min;
  int64_t raw_max;
} aarvis_rx_signal_t;

extern const aarvis_rx_message_info_t aarvis_rx_messages[AARVIS_RX_MESSAGE_COUNT];
extern const aarvis_rx_signal_t aarvis_rx_signals[];
extern const uint8_t aarvis_rx_signal_count;

/* ---- what a frame check returns --------------------------------------- */
typedef enum {
  /* accepted: the message's data were updated */
  AARVIS_RX_OK = 0,           /* counter advanced by 1 */
  AARVIS_RX_OK_SOME_LOST,     /* advanced by 2..max_delta_counter: lost = delta - 1 */
  AARVIS_RX_INITIAL,          /* the first good frame after init: sets the reference */
  /* E2E good, data not used */
  AARVIS_RX_SYNC,             /* re-synchronising after WRONGSEQUENCE / long silence */
  AARVIS_RX_REPEATED,         /* counter unchanged: the same data again (stale) */
  AARVIS_RX_WRONG_SEQUENCE,   /* counter jumped more than max_delta_counter */
  /* refused */
  AARVIS_RX_WRONG_CRC,        /* CRC mismatch: corrupt, or an unknown sender */
  AARVIS_RX_WRONG_DATA_ID,    /* CRC matches another ICD message: masquerade / mis-routing */
  AARVIS_RX_WRONG_LENGTH,     /* DLC != 8, or an extended-ID frame on an ICD ID */
  AARVIS_RX_BAD_VALUE,        /* E2E good, but an invalid enum or a reserved bit set */
  AARVIS_RX_NOT_ICD,          /* not an ICD ID (ignored, not counted) */
  /* from aarvis_rx_get only */
  AARVIS_RX_NO_NEW_DATA,      /* no further accepted DROGUE_POS since the last get */
  AARVIS_RX_STATUS_COUNT
} aarvis_rx_status_t;

const char* aarvis_rx_status_name(aarvis_rx_status_t status);
/* True for OK, OK_SOME_LOST and INITIAL. */
int aarvis_rx_accepted(aarvis_rx_status_t status);

/* ---- decoded messages (raw integer units) ------------------------------- */
#define AARVIS_RX_STATE_STANDBY 0
#define AARVIS_RX_STATE_DETECTING 1
#define AARVIS_RX_STATE_TRACKING 2
#define AARVIS_RX_STATE_COASTING 3
#define AARVIS_RX_STATE_LOST 4
#define AARVIS_RX_PL_NONE 4095u        /* PL raw: no estimate, or >= 40.95 m */
#define AARVIS_RX_LATENCY_NO_FRAME 0xFFFFu /* Latency raw: no frame this cycle */

typedef struct { /* DROGUE_POS: probe frame, mm */
  int32_t x_mm, y_mm, z_mm;
  uint8_t state; /* AARVIS_RX_STATE_* */
  uint8_t valid;
} aarvis_rx_pos_t;
typedef struct { uint32_t sigma_mm[3]; } aarvis_rx_quality_t;
typedef struct {
  uint8_t fired_mae, fired_jump, fired_in_image;
  uint32_t mae_half_grey;  /* 0.5 grey levels */
  uint32_t jump_xy_dpx;    /* 0.1 px */
  uint32_t jump_w_dpx;     /* 0.1 px */
  uint32_t in_image_half_pct; /* 0.5 %, <= 200 */
  uint32_t latency_10us;   /* 0.01 ms; AARVIS_RX_LATENCY_NO_FRAME = none */
} aarvis_rx_criteria_t;
typedef struct {
  int32_t x_mm, y_mm, z_mm;
  uint8_t source; /* 0 none, 1 detector, 2 tracker */
  uint8_t valid;
} aarvis_rx_raw_t;
typedef struct {
  uint32_t pl_cm[3]; /* rounded up; AARVIS_RX_PL_NONE = no bound */
  uint32_t reasons;  /* integrity reason bits 0..9 */
} aarvis_rx_integrity_t;
typedef struct {
  uint8_t tracking_enabled;
  uint8_t health;          /* STATUS_A bits 16..23 (docs/icd.md) */
  uint32_t timing_slips;   /* mod 2^16 */
  uint32_t dropped_frames; /* mod 2^16 */
  uint32_t cycle_time_max_100us;
} aarvis_rx_status_a_t;
typedef struct { uint32_t can_errors, commands_accepted, commands_rejected; } aarvis_rx_status_b_t;
typedef struct { uint8_t version[3]; uint32_t uptime_s; } aarvis_rx_status_c_t;

typedef struct { /* DROGUE_VEL */
  int32_t v_cms[3];       /* cm/s, probe frame */
  uint32_t sigma_v_raw[3]; /* 0.02 m/s, rounded up; AARVIS_RX_SIGMA_V_NONE = none */
  uint8_t valid;
} aarvis_rx_vel_t;
#define AARVIS_RX_SIGMA_V_NONE 63u
#define AARVIS_RX_SYNC_NONE 0     /* sample time on aarvis's clock (us since start) */
#define AARVIS_RX_SYNC_SYNCED 1   /* on the FC's clock (TIME_SYNC) */
#define AARVIS_RX_SYNC_HOLDOVER 2 /* on the FC's clock, last sync older than aarvis's timeout */
#define AARVIS_RX_MODE_STANDBY 0
#define AARVIS_RX_MODE_SEARCH 1
#define AARVIS_RX_MODE_ESTIMATE 2
typedef struct { /* DROGUE_TIME */
  uint32_t sample_time_us; /* when DROGUE_POS is true, mod 2^32 */
  uint8_t sync;            /* AARVIS_RX_SYNC_* */
  uint8_t filter_resets;   /* filter starts, mod 256 */
  uint8_t mode;            /* AARVIS_RX_MODE_* */
  uint8_t icd_version;
} aarvis_rx_time_t;
#define AARVIS_RX_HEALTH_OK 0
#define AARVIS_RX_HEALTH_WARNING 1
#define AARVIS_RX_HEALTH_ERROR 2
#define AARVIS_RX_HEALTH_CRITICAL 3
typedef struct { /* NODE_STATUS */
  uint8_t health;  /* AARVIS_RX_HEALTH_* */
  uint8_t node_id; /* 1..127, 0 = not configured */
  uint8_t mode;    /* 0 operational, 1 initialization, 2 maintenance (standby) */
  uint32_t uptime_s;
} aarvis_rx_node_t;

/* Decoders of one 8-byte payload (no E2E: aarvis_rx_feed does that first).
 * Return AARVIS_RX_OK or AARVIS_RX_BAD_VALUE (and then leave *out as is). */
aarvis_rx_status_t aarvis_rx_decode_pos(const uint8_t data[8], aarvis_rx_pos_t* out);
aarvis_rx_status_t aarvis_rx_decode_quality(const uint8_t data[8], aarvis_rx_quality_t* out);
aarvis_rx_status_t aarvis_rx_decode_criteria(const uint8_t data[8], aarvis_rx_criteria_t* out);
aarvis_rx_status_t aarvis_rx_decode_raw(const uint8_t data[8], aarvis_rx_raw_t* out);
aarvis_rx_status_t aarvis_rx_decode_integrity(const uint8_t data[8], aarvis_rx_integrity_t* out);
aarvis_rx_status_t aarvis_rx_decode_status_a(const uint8_t data[8], aarvis_rx_status_a_t* out);
aarvis_rx_status_t aarvis_rx_decode_status_b(const uint8_t data[8], aarvis_rx_status_b_t* out);
aarvis_rx_status_t aarvis_rx_decode_status_c(const uint8_t data[8], aarvis_rx_status_c_t* out);
/* COMMAND code 1 standby, 2 track, 3 reset, 4 record-start, 5 record-stop. */
aarvis_rx_status_t aarvis_rx_decode_command(const uint8_t data[8], uint8_t* code);
aarvis_rx_status_t aarvis_rx_decode_vel(const uint8_t data[8], aarvis_rx_vel_t* out);
aarvis_rx_status_t aarvis_rx_decode_time(const uint8_t data[8], aarvis_rx_time_t* out);
aarvis_rx_status_t aarvis_rx_decode_node(const uint8_t data[8], aarvis_rx_node_t* out);
aarvis_rx_status_t aarvis_rx_decode_time_sync(const uint8_t data[8], uint64_t* previous_tx_us);

/* The raw value of signal `index` of aarvis_rx_signals in `data`. */
int64_t aarvis_rx_signal_raw(const uint8_t data[8], uint8_t index);

/* CRC-8H2F (poly 0x2F, init 0xFF, xorout 0xFF) and the E2E CRC of a payload:
 * over data[1..7] then the data ID. */
uint8_t aarvis_rx_crc8h2f(const uint8_t* bytes, uint8_t size);
uint8_t aarvis_rx_e2e_crc(const uint8_t data[8], uint8_t data_id);

/* The FC's COMMAND frame (ID base + 7, 8 bytes): code 1..5, counter 0..15
 * (+1 per command sent). Returns 0 for an invalid code (data untouched). */
int aarvis_rx_encode_command(uint8_t code, uint8_t counter, uint8_t data[8]);

/* The FC's TIME_SYNC frame (ID base + 12), DroneCAN GlobalTimeSync style:
 * send it at 1..10 Hz; each carries the FC's clock (us, the clock it passes
 * as now_us) at the transmission of its previous TIME_SYNC (0 the first
 * time; take the time when the CAN driver reports the frame sent). */
void aarvis_rx_encode_time_sync(uint64_t previous_tx_us, uint8_t counter, uint8_t data[8]);

/* ---- the E2E Profile 2 receiver state, one per message ------------------ */
typedef struct {
  uint8_t max_delta_counter_init; /* 1..15: largest accepted counter step */
  uint8_t sync_counter_init;      /* good frames in sequence needed after a resync */
  uint8_t max_no_new_or_repeated; /* repeats / no-data checks before a resync */
  uint32_t timeout_us;            /* stale after this long without an accepted frame */
} aarvis_rx_e2e_config_t;

typedef struct {
  uint8_t waiting_first;
  uint8_t last_counter;
  uint8_t max_delta_counter;
  uint8_t sync_counter;
  uint8_t no_new_or_repeated;
  uint8_t have_data;       /* data accepted at least once */
  uint8_t refused;         /* frames refused (length, CRC, data ID) since the last accepted */
  int64_t last_accepted_us;
  int64_t last_good_us;    /* last frame with a good CRC */
} aarvis_rx_e2e_state_t;

typedef struct { /* per message, since init; wrap at 2^32 */
  uint32_t frames;   /* every frame on the message's ID */
  uint32_t accepted; /* OK + OK_SOME_LOST + INITIAL, values valid */
  uint32_t initial;  /* INITIAL: first frame, or the first after a silence > timeout */
  /* Missing frames: (delta - 1) of OK_SOME_LOST less the frames refused in
   * between (counted in their own class), so every slot is in one class. */
  uint32_t lost;
  uint32_t repeated, wrong_sequence, sync, wrong_crc, wrong_data_id, wrong_length, bad_value;
} aarvis_rx_counts_t;

/* ---- the receiver ------------------------------------------------------- */
typedef struct {
  uint32_t base_id;
  aarvis_rx_e2e_config_t config[AARVIS_RX_MESSAGE_COUNT];
  aarvis_rx_e2e_state_t e2e[AARVIS_RX_MESSAGE_COUNT];
  aarvis_rx_counts_t counts[AARVIS_RX_MESSAGE_COUNT];
  uint8_t counter[AARVIS_RX_MESSAGE_COUNT]; /* alive counter of the last accepted frame */
  aarvis_rx_pos_t pos;
  aarvis_rx_quality_t quality;
  aarvis_rx_criteria_t criteria;
  aarvis_rx_raw_t raw;
  aarvis_rx_integrity_t integrity;
  aarvis_rx_status_a_t status_a;
  aarvis_rx_status_b_t status_b;
  aarvis_rx_status_c_t status_c;
  uint8_t command;
  aarvis_rx_vel_t vel;
  aarvis_rx_time_t time;
  aarvis_rx_node_t node;
  uint64_t time_sync_prev_tx_us;
  aarvis_rx_status_t pos_accepted; /* result of the latest accepted DROGUE_POS */
  aarvis_rx_status_t pos_refused;  /* latest refused DROGUE_POS since the last get */
  uint8_t pos_new;                 /* an accepted DROGUE_POS since the last get */
} aarvis_rx_t;

/* Defaults (docs/icd.md, "The receiver library"): 60 Hz messages
 * max_delta_counter 3, sync 2, 3 repeats, timeout 50 ms; STATUS max delta 3,
 * timeout 1 s. base_id must be 0..0x7F7; returns 0 otherwise. */
int aarvis_rx_init(aarvis_rx_t* rx, uint32_t base_id);

/* Checks and, if accepted, decodes one received frame. now_us: the FC's
 * clock at reception (monotonic, microseconds). */
aarvis_rx_status_t aarvis_rx_feed(aarvis_rx_t* rx, uint32_t can_id, int is_extended, uint8_t dlc,
                                  const uint8_t* data, int64_t now_us);

/* What the FC steers on: the latest DROGUE_POS with the QUALITY, INTEGRITY
 * and CRITERIA frames of the same cycle (same alive counter). */
typedef struct {
  int32_t x_mm, y_mm, z_mm;       /* probe frame (docs/icd.md "The probe frame") */
  uint32_t sigma_mm[3];           /* 1-sigma per axis; valid if sigma_valid */
  uint32_t pl_cm[3];              /* protection level; AARVIS_RX_PL_NONE = none */
  uint32_t latency_10us;          /* exposure -> send; AARVIS_RX_LATENCY_NO_FRAME = none */
  uint8_t valid;      /* use x/y/z: Valid bit, state tracking/coasting, accepted, not stale */
  uint8_t state;      /* AARVIS_RX_STATE_* of the latest DROGUE_POS */
  uint8_t sigma_valid, pl_valid, latency_valid; /* paired by counter with that POS */
  uint8_t health;     /* STATUS_A health bits */
  uint8_t status_ok;  /* STATUS_A accepted and not stale */
  /* Since the last get: the latest accepted DROGUE_POS's result (OK,
   * OK_SOME_LOST, INITIAL); else why the latest one was refused; else
   * NO_NEW_DATA. */
  aarvis_rx_status_t e2e;
  int64_t age_us;     /* now - reception of the latest accepted DROGUE_POS (-1: never) */
  /* ICD v2, each paired by counter with that DROGUE_POS (else not valid): */
  int32_t v_cms[3];            /* DROGUE_VEL, cm/s */
  uint32_t sigma_v_cms[3];     /* 1-sigma, cm/s (rounded up); AARVIS_RX_SIGMA_V_NONE_CMS = none */
  uint8_t vel_valid;           /* VelValid, paired, and the position valid */
  uint8_t time_valid;          /* DROGUE_TIME paired */
  uint8_t sync;                /* AARVIS_RX_SYNC_* */
  uint32_t sample_time_us;     /* when the position is true, mod 2^32 */
  /* now - sample time, on the FC's clock (sync SYNCED or HOLDOVER), else -1;
   * valid also requires it to be within the DROGUE_POS timeout. */
  int64_t sample_age_us;
  uint8_t filter_resets;       /* changes when the estimate restarted */
  uint8_t mode;                /* AARVIS_RX_MODE_* */
  uint8_t icd_version;         /* 0 before the first DROGUE_TIME (a v1 sensor sends none) */
  uint8_t node_health;         /* NODE_STATUS AARVIS_RX_HEALTH_* */
  uint8_t node_id;
  uint32_t uptime_s;
  uint8_t node_ok;             /* NODE_STATUS accepted within its timeout */
} aarvis_rx_output_t;
#define AARVIS_RX_SIGMA_V_NONE_CMS 0xFFFFFFFFu

void aarvis_rx_get(aarvis_rx_t* rx, int64_t now_us, aarvis_rx_output_t* out);

/* True if message m had an accepted frame within its timeout. */
int aarvis_rx_fresh(const aarvis_rx_t* rx, uint8_t message, int64_t now_us);

#ifdef __cplusplus
}
#endif
#endif /* AARVIS_RX_H */
