/* SPDX-License-Identifier: Apache-2.0 */
/* acal-canmsg: the activecal CAN protocol from the command line. */
#include <ctype.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"

static const char synopsis[] =
  "usage: acal-canmsg [--base ID] [--node N] COMMAND ...\n"
  "Encode and decode activecal CAN messages (docs/can-protocol.md).\n"
  "\n"
  "  start [--model auto|none|radial|full] [--no-plan] [--mount eye-in-hand|eye-to-hand]\n"
  "        [--lens paper|opencv] [--plan-k3]               a start command\n"
  "  abort | status                                       abort, status request\n"
  "      each prints the frame as cansend takes it: ID#HEXDATA\n"
  "  decode [FILE]        read frames (cansend 'ID#HEX', candump '-L' or default\n"
  "                       'can0  ID  [8]  B0 .. B7' lines) from FILE or standard\n"
  "                       input; print each message, reassembling segmented ones;\n"
  "                       rejected frames are reported with the reason\n"
  "  sample               frames of every message with fixed example values, and\n"
  "                       the values as JSON on lines starting with '#'\n"
  ;
enum { OPT_BASE = 1, OPT_NODE, OPT_MODEL, OPT_NO_PLAN, OPT_MOUNT, OPT_LENS, OPT_PLAN_K3 };
static const tool_opt options[] = {
  {"base", "ID", OPT_BASE, "identifier base (default 0x400)"},
  {"node", "N", OPT_NODE, "(default 1)"},
  TOOL_OPT_END};
/* The command's fields: start's (abort and status take them too). */
static const tool_opt command_options[] = {
  {"model", "M", OPT_MODEL,
   "start: auto (default) | none | radial | full; with\n--lens opencv the models are none, k1k2 (opencv-k1k2)\n"
   "and full (opencv: k1 k2 p1 p2 k3), auto identifies\namong OpenCV's models (the codes: docs/can-protocol.md)"},
  {"no-plan", NULL, OPT_NO_PLAN, "start: the initial motions only, no planned sequence"},
  {"mount", "M", OPT_MOUNT, "start: eye-in-hand (default) | eye-to-hand"},
  {"lens", "L", OPT_LENS, "start: paper (default) | opencv"},
  {"plan-k3", NULL, OPT_PLAN_K3,
   "start (with --lens opencv, auto): plans to tell whether\nthe lens needs k3 (256 stations, docs/results.md)"},
  TOOL_OPT_END};
static const char epilog[] =
  "Exit status: 0 done, 1 a frame was rejected (decode), 2 bad arguments.\n"
  ;

static void print_frames(const acal_can_frame *f, int n) {
  for (int k = 0; k < n; k++) {
    printf("%03X#", (unsigned)f[k].id);
    for (int b = 0; b < f[k].len; b++) printf("%02X", f[k].data[b]);
    printf("\n");
  }
}

static int parse_line(const char *line, acal_can_frame *f) {
  memset(f, 0, sizeof *f);
  const char *h = strchr(line, '#');
  unsigned id;
  if (h) { /* [ (ts) iface ] ID#HEX */
    const char *s = h;
    while (s > line && s[-1] != ' ') s--;
    if (sscanf(s, "%x#", &id) != 1) return -1;
    const char *d = h + 1;
    int n = 0;
    while (d[0] && d[1] && d[0] != '\n' && d[0] != ' ' && n < 9) {
      unsigned b;
      if (sscanf(d, "%2x", &b) != 1) return -1;
      if (n < 8) f->data[n] = (uint8_t)b;
      n++; d += 2;
    }
    if (n > 8) return -1;
    f->id = id; f->len = (uint8_t)n;
    return 0;
  }
  char ifc[32];
  unsigned len, b[8];
  int got = sscanf(line, "%31s %x [%u] %x %x %x %x %x %x %x %x", ifc, &id, &len, &b[0], &b[1], &b[2], &b[3], &b[4], &b[5], &b[6], &b[7]);
  if (got < 3 || len > 8 || got != 3 + (int)len) return -1;
  f->id = id; f->len = (uint8_t)len;
  for (unsigned k = 0; k < len; k++) f->data[k] = (uint8_t)b[k];
  return 0;
}

/* The CAN result's signal name of slot s, in lower case ("fx", "roll"). */
static const char *slot_name(int s) {
  static char buf[32];
  int k = acal_param_at_slot(s), n = 0;
  for (const char *c = k >= 0 ? acal_params[k].can : "?"; *c && n < 31; c++) buf[n++] = (char)tolower((unsigned char)*c);
  buf[n] = 0;
  return buf;
}

int main(int argc, char **argv) {
  const char *prog = "acal-canmsg";
  acal_can_ids ids;
  acal_can_ids_default(&ids);
  acal_can_command c = {0, 0, 1, 0, 0, 0}; /* start's, abort's, status's fields */
  const char *cmd = NULL, *file = NULL, *field_given = NULL, *model_arg = NULL; /* a field's option, refused by decode and sample */
  tool_args args = {prog, synopsis, {options, command_options}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *a = args.given, *v = args.value;
    if (id >= OPT_MODEL) field_given = a; /* the fields' ids follow the others */
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL:
      if (!cmd) {
        cmd = v;
        static const char *const commands[] = {"start", "abort", "status", "decode", "sample"};
        int known = 0;
        for (int q = 0; q < 5; q++) known |= !strcmp(cmd, commands[q]);
        if (!known) { fprintf(stderr, "%s: unknown command '%s' (see --help)\n", prog, cmd); return 2; }
      } else if (!strcmp(cmd, "decode") && !file) file = v;
      else { fprintf(stderr, "%s: unexpected argument '%s' (see --help)\n", prog, v); return 2; }
      break;
    case OPT_BASE: ids.base = (uint16_t)tool_arg_long(prog, a, v, 0, 0x7a0); break;
    case OPT_NODE: ids.node = (uint8_t)tool_arg_long(prog, a, v, 0, 15); break;
    case OPT_NO_PLAN: c.plan = 0; break;
    case OPT_MODEL: model_arg = v; break; /* parsed once the lens is known */
    case OPT_MOUNT: c.mount = (uint8_t)tool_arg_mount(prog, a, v); break;
    case OPT_LENS: c.lens = (uint8_t)tool_arg_lens(prog, a, v); break;
    case OPT_PLAN_K3: c.plan_k3 = 1; break;
    }
  }
  if (!cmd) { fprintf(stderr, "%s: no command (see --help)\n", prog); return 2; }
  acal_can_frame f[ACAL_CAN_MAX_FRAMES];
  const int command = !strcmp(cmd, "start") ? ACAL_CAN_CMD_START : !strcmp(cmd, "abort") ? ACAL_CAN_CMD_ABORT
                    : !strcmp(cmd, "status") ? ACAL_CAN_CMD_STATUS : 0;
  if (!command && field_given) {
    fprintf(stderr, "%s: %s is for start, abort and status, not %s (see --help)\n", prog, field_given, cmd); return 2;
  }
  if (command) {
    c.command = (uint8_t)command;
    if (model_arg && strcmp(model_arg, "auto")) { /* the lens's models that have a code */
      const acal_model want = tool_arg_model(prog, "--model", model_arg, (acal_lens)c.lens, "auto");
      acal_model m;
      int code = 3;
      while (code > 0 && (acal_can_model((uint8_t)code, (acal_lens)c.lens, &m) || m != want)) code--;
      if (!code) {
        fprintf(stderr, "%s: --model %s has no start command code; with --lens %s: auto", prog, model_arg, acal_lens_name((acal_lens)c.lens));
        for (uint8_t q = 1; q <= 3; q++) {
          acal_can_model(q, (acal_lens)c.lens, &m);
          fprintf(stderr, "%s%s", q == 3 ? " or " : ", ", acal_model_name(m));
        }
        fprintf(stderr, "\n");
        return 2;
      }
      c.model = (uint8_t)code;
    }
    acal_active_config cfg; /* the daemon's rules: the only one the options can break is the k3 plan's */
    acal_active_config_default(&cfg);
    if (c.command == ACAL_CAN_CMD_START && acal_can_command_config(&c, &cfg)) {
      fprintf(stderr, "%s: --plan-k3 needs --lens opencv, --model auto and the plan\n", prog); return 2;
    }
    acal_can_encode_command(&ids, &c, f);
    print_frames(f, 1);
    return 0;
  }
  if (!strcmp(cmd, "sample")) {
    c = (acal_can_command){ACAL_CAN_CMD_START, 2, 1, ACAL_MOUNT_EYE_TO_HAND, 0, 0};
    acal_can_encode_command(&ids, &c, f);
    printf("# {\"message\": \"ACAL_COMMAND\", \"Command\": 1, \"Plan\": 1, \"Model\": 2, \"Mount\": 1, \"Lens\": 0, \"PlanK3\": 0}\n");
    print_frames(f, 1);
    c.lens = ACAL_LENS_OPENCV; c.model = 3; c.mount = ACAL_MOUNT_EYE_IN_HAND;
    acal_can_encode_command(&ids, &c, f);
    printf("# {\"message\": \"ACAL_COMMAND\", \"Command\": 1, \"Plan\": 1, \"Model\": 3, \"Mount\": 0, \"Lens\": 1, \"PlanK3\": 0}\n");
    print_frames(f, 1);
    c.model = 0; c.plan_k3 = 1;
    acal_can_encode_command(&ids, &c, f);
    printf("# {\"message\": \"ACAL_COMMAND\", \"Command\": 1, \"Plan\": 1, \"Model\": 0, \"Mount\": 0, \"Lens\": 1, \"PlanK3\": 1}\n");
    print_frames(f, 1);
    acal_can_status s = {ACAL_CAN_MOVING, 17, 12, 49, 23, 1, 3};
    acal_can_encode_status(&ids, &s, f);
    printf("# {\"message\": \"ACAL_STATUS\", \"State\": 1, \"Phase\": 1, \"Error\": 17, \"Station\": 12, \"Stations\": 49, \"Progress\": 23, \"Rejected\": 3}\n");
    print_frames(f, 1);
    acal_can_heartbeat h = {ACAL_CAN_DONE, 200, 123456789u};
    acal_can_encode_heartbeat(&ids, &h, f);
    printf("# {\"message\": \"ACAL_HEARTBEAT\", \"State\": 4, \"Counter\": 200, \"UptimeMs\": 123456789}\n");
    print_frames(f, 1);
    acal_can_pose p = {42, {612.5f, -33.25f, 451.125f}, {0.0f, 1.0f, 0.0f, 0.0f}};
    acal_can_encode_pose(&ids, ACAL_CAN_POSE, 7, &p, f);
    printf("# {\"message\": \"ACAL_POSE\", \"Station\": 42, \"Counter\": 7, \"Tx\": 612.5, \"Ty\": -33.25, \"Tz\": 451.125, \"Qw\": 0, \"Qx\": 1, \"Qy\": 0, \"Qz\": 0}\n");
    print_frames(f, ACAL_CAN_POSE_FRAMES);
    acal_can_result r = {1, 2, 6, 98, 0.25f, 0.5f, {0}, {0}, ACAL_MOUNT_EYE_TO_HAND};
    printf("# {\"message\": \"ACAL_RESULT\", \"Counter\": 9, \"Valid\": 1, \"Model\": 2, \"Iterations\": 6, \"StationsUsed\": 98, \"Mount\": 1, \"RmsPx\": 0.25, \"Sigma0Px\": 0.5");
    for (int i = 0; i < ACAL_CAN_RESULT_VALUES; i++) {
      r.value[i] = (float)(100 + i) / 8; r.sigma[i] = (float)(1 + i) / 64;
      const char *dbc = acal_params[acal_param_at_slot(i)].can;
      printf(", \"%s\": %.9g, \"Sigma%s\": %.9g", dbc, (double)r.value[i], dbc, (double)r.sigma[i]);
    }
    printf("}\n");
    acal_can_encode_result(&ids, 9, &r, f);
    print_frames(f, ACAL_CAN_RESULT_FRAMES);
    /* OpenCV's lens: k2 k3 and their sigmas in four more frames, the CRC in the last */
    r.model = ACAL_MODEL_CV_K3; r.mount = ACAL_MOUNT_EYE_IN_HAND;
    printf("# {\"message\": \"ACAL_RESULT\", \"Counter\": 10, \"Valid\": 1, \"Model\": 6, \"Iterations\": 6, \"StationsUsed\": 98, \"Mount\": 0, \"RmsPx\": 0.25, \"Sigma0Px\": 0.5");
    for (int i = 0; i < ACAL_CAN_RESULT_SLOTS; i++) {
      r.value[i] = (float)(100 + i) / 8 * (i >= ACAL_CAN_RESULT_VALUES ? -0.001f : 1); r.sigma[i] = (float)(1 + i) / 64;
      const char *dbc = acal_params[acal_param_at_slot(i)].can;
      printf(", \"%s\": %.9g, \"Sigma%s\": %.9g", dbc, (double)r.value[i], dbc, (double)r.sigma[i]);
    }
    printf("}\n");
    acal_can_encode_result(&ids, 10, &r, f);
    print_frames(f, acal_can_result_frames(r.model));
    return 0;
  }
  /* decode */
  FILE *in = file ? fopen(file, "r") : stdin;
  if (!in) { perror(file); return 2; }
  acal_can_rx rx[3];
  acal_can_rx_init(&rx[0], &ids, ACAL_CAN_MOTION);
  acal_can_rx_init(&rx[1], &ids, ACAL_CAN_POSE);
  acal_can_rx_init(&rx[2], &ids, ACAL_CAN_RESULT);
  const char *name = file ? file : "stdin";
  char *line = NULL;
  size_t cap = 0;
  int lineno = 0, bad = 0;
  long n;
  while ((n = tool_read_line(in, &line, &cap, name, lineno + 1)) >= 0) {
    lineno++;
    if (line[0] == '#' || line[0] == '\n') continue;
    acal_can_frame fr;
    acal_can_msg m;
    if (parse_line(line, &fr)) { fprintf(stderr, "%s: line %d: not a CAN frame\n", prog, lineno); bad = 1; continue; }
    if (acal_can_classify(&ids, fr.id, &m)) continue; /* another node's traffic */
    acal_status st = ACAL_OK;
    if (m == ACAL_CAN_COMMAND) {
      acal_can_command c;
      if (!(st = acal_can_decode_command(&ids, &fr, &c)))
        printf("command %s model %d plan %d mount %s lens %s%s\n", c.command == 1 ? "start" : c.command == 2 ? "abort" : "status", c.model, c.plan,
               acal_mount_name(c.mount), acal_lens_name((acal_lens)c.lens), c.plan_k3 ? " plan-k3" : "");
    } else if (m == ACAL_CAN_STATUS) {
      acal_can_status s;
      if (!(st = acal_can_decode_status(&ids, &fr, &s)))
        printf("status state %d phase %d station %d/%d progress %d%% error %d (%s) rejected %d\n", s.state, s.phase, s.station, s.stations,
               s.progress, s.error, acal_strerror((acal_status)s.error), s.rejected);
    } else if (m == ACAL_CAN_HEARTBEAT) {
      acal_can_heartbeat h;
      if (!(st = acal_can_decode_heartbeat(&ids, &fr, &h))) printf("heartbeat state %d counter %d uptime %u ms\n", h.state, h.counter, (unsigned)h.uptime_ms);
    } else {
      acal_can_rx *r = &rx[m == ACAL_CAN_MOTION ? 0 : m == ACAL_CAN_POSE ? 1 : 2];
      int done = 0;
      st = acal_can_rx_feed(r, &fr, &done);
      if (done && m != ACAL_CAN_RESULT) {
        acal_can_pose p;
        if (!(st = acal_can_rx_pose(r, &p)))
          printf("%s station %d t %.4f %.4f %.4f q %.7f %.7f %.7f %.7f\n", m == ACAL_CAN_MOTION ? "motion" : "pose", p.station, (double)p.t[0],
                 (double)p.t[1], (double)p.t[2], (double)p.q[0], (double)p.q[1], (double)p.q[2], (double)p.q[3]);
      } else if (done) {
        acal_can_result res;
        if (!(st = acal_can_rx_result(r, &res))) {
          printf("result valid %d model %d iterations %d stations %d mount %s rms %.4f sigma0 %.4f", res.valid, res.model, res.iterations,
                 res.stations, acal_mount_name(res.mount), (double)res.rms_px, (double)res.sigma0_px);
          if (res.mount) printf(" (camera -> base)");
          int slots = acal_can_result_frames(res.model) == ACAL_CAN_RESULT_FRAMES_OPENCV ? ACAL_CAN_RESULT_SLOTS : ACAL_CAN_RESULT_VALUES;
          for (int i = 0; i < slots; i++) printf(" %s %.7g+-%.3g", slot_name(i), (double)res.value[i], (double)res.sigma[i]);
          printf("\n");
        }
      }
    }
    if (st) { fprintf(stderr, "%s: line %d: %s\n", prog, lineno, acal_strerror(st)); bad = 1; }
  }
  free(line);
  if (n == -2) bad = 1;
  if (in != stdin) fclose(in);
  return bad;
}
