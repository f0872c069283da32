#!/usr/bin/env node
// An autopilot emulator (PX4 or ArduCopter) on node-mavlink, an implementation of MAVLink
// independent of the project's C++ codec, for checking the agent's MAVLink 2 vehicle link
// over a real UDP socket. docs/mavlink-emulator.md has the CLI, the stdin/stdout protocol and
// what is not emulated. Nothing here uses the project's C++ code.
//
// Usage: node emulator.mjs --autopilot px4|ardupilot [--listen 127.0.0.1:0] [--agent HOST:PORT]
//   [--system-id 1] [--signing-key HEX64] [--hover-thrust 0.5] [--seed N] [--no-rc]
//   [--of-loss-t 1.0] [--obl-rc-act 0] [--disarm-land 2] [--disarm-preflight 10]
//   [--guid-timeout 3] [--guid-options 8] [--disarm-delay 10] [--yaw-rate-integrates]
//
// RULES IMPLEMENTED (sources: https://docs.px4.io/main/en/flight_modes/offboard.html,
// https://docs.px4.io/main/en/advanced_config/parameter_reference.html,
// https://ardupilot.org/dev/docs/copter-commands-in-guided-mode.html,
// https://ardupilot.org/copter/docs/parameters.html; texts of STATUSTEXTs are modelled on the
// autopilots' messages, not copied from one firmware version).
// Both:
//  - HEARTBEAT 1 Hz from component 1: type QUADROTOR, base_mode CUSTOM_MODE_ENABLED |
//    SAFETY_ARMED (armed) | the autopilot's mode-dependent flags (below), system_status
//    STANDBY (disarmed) / ACTIVE (armed).
//  - Commands and set-points are obeyed only when addressed to us: target_system = our system
//    id or 0, target_component = 1 or 0. Every addressed COMMAND_LONG / COMMAND_INT gets one
//    COMMAND_ACK; commands not emulated: UNSUPPORTED.
//  - MAV_CMD_COMPONENT_ARM_DISARM: param1 1 arm / 0 disarm; param2 21196 forces a disarm in
//    the air; a normal disarm is refused unless landed.
//  - Position estimate: the last VISION_POSITION_ESTIMATE or ODOMETRY (frame LOCAL_NED,
//    LOCAL_FRD, VISION_NED or MOCAP_NED) received less than 0.5 s ago, propagated with the
//    (true) velocity, as an EKF fusing external vision; older = no position estimate.
//    Height for altitude-holding modes: the true height (a barometer).
//  - Land detector: landed after 1 s on the floor with thrust unable to lift; not landed as
//    soon as it leaves the floor. EXTENDED_SYS_STATE: ON_GROUND if landed; LANDING in a land
//    mode; TAKEOFF from lift-off until 0.5 m above the floor (or 5 s); IN_AIR otherwise.
//  - TIMESYNC: a request (tc1 == 0) is answered with tc1 = our time since boot in ns, ts1
//    echoed. Our own TIMESYNC requests are not sent.
// PX4 (autopilot 12):
//  - custom_mode = main_mode << 16 | sub_mode << 24: MANUAL 1, ALTCTL 2, POSCTL 3,
//    AUTO 4 (sub LOITER 3, LAND 6), OFFBOARD 6, STABILIZED 7. Starts in MANUAL. base_mode
//    adds MANUAL_INPUT|STABILIZE (MANUAL, STABILIZED, ALTCTL), +GUIDED (POSCTL),
//    AUTO|GUIDED|STABILIZE (AUTO.*, OFFBOARD).
//  - DO_SET_MODE: param1 must have MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 main mode,
//    param3 sub mode. SET_MODE (custom_mode encoded as above) does the same and is acked as
//    COMMAND_ACK for MAV_CMD_DO_SET_MODE. A refused switch: TEMPORARILY_REJECTED + STATUSTEXT.
//  - Offboard signal: SET_ATTITUDE_TARGET / SET_POSITION_TARGET_LOCAL_NED addressed to us,
//    each less than 0.5 s after the previous (> 2 Hz). OFFBOARD (and arming in OFFBOARD) is
//    refused unless that stream has lasted more than 1 s; OFFBOARD with position/velocity
//    set-points also needs a position estimate.
//  - Offboard loss: armed in OFFBOARD with no set-point for COM_OF_LOSS_T (1.0 s) -> the
//    COM_OBL_RC_ACT failsafe (0 = Position) through PX4's fallback chain Position (needs a
//    position estimate and RC) -> Altitude (needs RC) -> Stabilized (needs RC) -> Hold (needs
//    a position estimate) -> Land (always; PX4 reports Descend as AUTO.LAND). RC (the pilot of
//    the stdin pilot_mode command) is present unless --no-rc. So by default: Position with a
//    position estimate, else Altitude; with --no-rc: Hold, else Land. Same chain when
//    OFFBOARD position control or POSCTL / AUTO.LOITER loses the position estimate (from
//    POSCTL the chain starts at Altitude). STATUSTEXT on each failsafe.
//  - Arming: allowed in MANUAL, STABILIZED, ALTCTL, POSCTL, AUTO.LOITER and OFFBOARD (with
//    the offboard signal); refused in AUTO.LAND; refused with the stdin reason after
//    refuse_arm (COMMAND_ACK DENIED + STATUSTEXT CRITICAL), also for param2 21196 (PX4 runs
//    the checks for any external arm command). Disarm while not landed: DENIED +
//    "Disarming denied: not landed".
//  - Auto-disarm: COM_DISARM_LAND (2 s) after landing once it has flown; COM_DISARM_PRFLT
//    (10 s) after arming if it never took off.
//  - SET_ATTITUDE_TARGET (q NED/FRD w,x,y,z; thrust 0..1; body rates FRD): stored at any time,
//    flown in OFFBOARD. The attitude follows q (first order, 0.08 s); body rates whose
//    type_mask bit is clear are added as feed-forward (PX4's yaw_sp_move_rate), so yaw turns
//    at body_yaw_rate only while q's yaw keeps moving with it. Bit 7 (attitude ignore): rate
//    control from the body rates. Bit 6 (thrust ignore): the previous thrust is kept.
//    thrust_body (bit 5) is not used (PX4 uses thrust).
//  - SET_POSITION_TARGET_LOCAL_NED (MAV_FRAME_LOCAL_NED only): position/velocity/acceleration
//    by type_mask bits (NaN = ignored), yaw or yaw_rate; flown with the emulator's own
//    position loop on the position estimate.
//  - MAV_CMD_NAV_LAND -> AUTO.LAND (descent 0.7 m/s = MPC_LAND_SPEED).
// ArduCopter (autopilot 3):
//  - custom_mode = mode number: STABILIZE 0, ALT_HOLD 2, GUIDED 4, LOITER 5, LAND 9,
//    GUIDED_NOGPS 20 (others UNSUPPORTED). Starts in STABILIZE. base_mode adds
//    STABILIZE|MANUAL_INPUT and GUIDED for GUIDED/LOITER, as ArduCopter.
//  - DO_SET_MODE: param1 CUSTOM_MODE_ENABLED, param2 mode number. SET_MODE is acked as
//    COMMAND_ACK with command = 11 (the SET_MODE message id), as ArduPilot does. GUIDED and
//    LOITER need a position estimate: else FAILED + "Mode change to X failed: requires
//    position".
//  - SET_ATTITUDE_TARGET is obeyed only in GUIDED or GUIDED_NOGPS, and only with attitude and
//    thrust not ignored (type_mask bits 6, 7 clear); others are ignored. The quaternion is
//    the target and is rotated by the non-ignored body rates between messages (which are
//    also feed-forward), as AC_AttitudeControl::input_quaternion; a zero quaternion = rate
//    control. thrust: with GUID_OPTIONS bit 3 (value 8, the emulator's default, which the
//    agent needs) it is thrust 0..1 (hover = MOT_THST_HOVER); without it, a climb rate
//    (0.5 = hold, 1 = WPNAV_SPEED_UP 2.5 m/s, 0 = WPNAV_SPEED_DN 1.5 m/s down).
//  - GUID_TIMEOUT (3 s) with no attitude target: level attitude, yaw held, zero climb rate.
//    Entering GUIDED_NOGPS starts that way too (set-points sent before entering are not used).
//  - SET_POSITION_TARGET_LOCAL_NED only in GUIDED (needs a position estimate); velocity and
//    acceleration targets time out after GUID_TIMEOUT (stop).
//  - Arming: allowed in STABILIZE, ALT_HOLD, GUIDED_NOGPS, and GUIDED/LOITER with a position
//    estimate; "Arm: Mode not armable" in LAND. Refusals: COMMAND_ACK FAILED (ArduPilot's
//    result) + STATUSTEXT CRITICAL. refuse_arm is bypassed by param2 2989 (ArduPilot's forced
//    arm). A disarm while not landed without param2 21196: FAILED.
//  - Auto-disarm: landed for DISARM_DELAY (10 s) while armed outside STABILIZE; in LAND at
//    once when landed.
//  - Position estimate lost in GUIDED/LOITER: EKF failsafe (FS_EKF_ACTION 1) -> LAND.
//  - MAV_CMD_NAV_LAND -> LAND (descent 0.5 m/s = LAND_SPEED).
// --yaw-rate-integrates (not the default; ArduCopter 4.0's use_yaw_rate behaviour): with the
// yaw-rate bit clear, q gives roll and pitch only and the yaw target integrates body_yaw_rate
// (from the vehicle's yaw when the set-point stream starts), for both autopilots.
// Physics: rigid body in NED, 250 Hz fixed step on wall-clock time; attitude follows the
// set-point quaternion with a first-order time constant of 0.08 s plus feed-forward rates;
// acceleration = thrust / hover_thrust * g along body -z + gravity - 0.25/s * velocity (linear
// drag); floor at z = 0 (level, at rest and landed while pressed on it); motors stop when
// disarmed. IMU noise from a seeded PRNG (--seed).
import dgram from "node:dgram";
import readline from "node:readline";
import {
  MavLinkPacketSplitter,
  MavLinkPacketParser,
  MavLinkProtocolV2,
  MavLinkPacketSignature,
  minimal,
  common,
  standard,
} from "node-mavlink";

// ---------------------------------------------------------------- command line
function usage(message) {
  if (message) process.stderr.write(`emulator: ${message}\n`);
  process.stderr.write(
    "usage: node emulator.mjs --autopilot px4|ardupilot [--listen HOST:PORT] [--agent HOST:PORT]\n" +
      "  [--system-id N] [--signing-key HEX64] [--hover-thrust T] [--seed N] [--no-rc]\n" +
      "  [--of-loss-t S] [--obl-rc-act N] [--disarm-land S] [--disarm-preflight S]\n" +
      "  [--guid-timeout S] [--guid-options N] [--disarm-delay S] [--yaw-rate-integrates]\n",
  );
  process.exit(2);
}

function parseHostPort(text, what) {
  const m = /^(.*):(\d+)$/.exec(text ?? "");
  if (!m || Number(m[2]) > 65535) usage(`${what}: expected HOST:PORT, got ${text}`);
  return { host: m[1].replace(/^\[|\]$/g, ""), port: Number(m[2]) };
}

function parseArgs(argv) {
  const o = {
    autopilot: null,
    listen: "127.0.0.1:0",
    agent: null,
    systemId: 1,
    signingKey: null,
    hoverThrust: 0.5,
    seed: 1,
    rc: true,
    ofLossT: 1.0,
    oblRcAct: 0,
    disarmLand: 2.0,
    disarmPreflight: 10.0,
    guidTimeout: 3.0,
    guidOptions: 8,
    disarmDelay: 10,
    yawRateIntegrates: false,
  };
  const num = (name, v, lo, hi) => {
    const x = Number(v);
    if (v === undefined || !Number.isFinite(x) || x < lo || x > hi) usage(`${name}: bad value ${v}`);
    return x;
  };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const v = () => argv[++i];
    switch (a) {
      case "--autopilot": o.autopilot = v(); break;
      case "--listen": o.listen = v(); break;
      case "--agent": o.agent = v(); break;
      case "--system-id": o.systemId = num(a, v(), 1, 255); break;
      case "--signing-key": o.signingKey = v(); break;
      case "--hover-thrust": o.hoverThrust = num(a, v(), 0.05, 0.95); break;
      case "--seed": o.seed = num(a, v(), 0, 2 ** 32 - 1); break;
      case "--no-rc": o.rc = false; break;
      case "--of-loss-t": o.ofLossT = num(a, v(), 0.05, 60); break;
      case "--obl-rc-act": o.oblRcAct = num(a, v(), 0, 7); break;
      case "--disarm-land": o.disarmLand = num(a, v(), -1, 600); break;
      case "--disarm-preflight": o.disarmPreflight = num(a, v(), -1, 600); break;
      case "--guid-timeout": o.guidTimeout = num(a, v(), 0.1, 60); break;
      case "--guid-options": o.guidOptions = num(a, v(), 0, 2 ** 31 - 1); break;
      case "--disarm-delay": o.disarmDelay = num(a, v(), 0, 127); break;
      case "--yaw-rate-integrates": o.yawRateIntegrates = true; break;
      case "-h": case "--help": usage(); break;
      default: usage(`unknown argument ${a}`);
    }
  }
  if (o.autopilot !== "px4" && o.autopilot !== "ardupilot") usage("--autopilot px4|ardupilot is required");
  o.listenAddr = parseHostPort(o.listen, "--listen");
  o.agentAddr = o.agent ? parseHostPort(o.agent, "--agent") : null;
  if (o.signingKey !== null) {
    if (!/^[0-9a-fA-F]{64}$/.test(o.signingKey)) usage("--signing-key: expected 64 hex digits (32 bytes)");
    o.key = Buffer.from(o.signingKey, "hex");
  }
  return o;
}

const opt = parseArgs(process.argv.slice(2));
const PX4 = opt.autopilot === "px4";
const SYSID = opt.systemId;
const COMPID = 1; // MAV_COMP_ID_AUTOPILOT1
const G = 9.80665;
const DT = 1 / 250;
const TAU_ATT = 0.08;
const DRAG = 0.25;
const VISION_TIMEOUT = 0.5;
const LAND_DETECT_TIME = 1.0;
const FORCE_DISARM_MAGIC = 21196;
const ARDU_FORCE_ARM_MAGIC = 2989;
const SIGNING_LINK_ID = 0;

// ---------------------------------------------------------------- clock, events, PRNG
const t0 = process.hrtime.bigint();
const nowS = () => Number(process.hrtime.bigint() - t0) / 1e9;
const bootMs = () => Math.floor(nowS() * 1000) >>> 0;
const round3 = (x) => Math.round(x * 1000) / 1000;

function emit(obj) {
  process.stdout.write(JSON.stringify({ ...obj, t: round3(nowS()) }) + "\n");
}
const limited = new Map();
// For events that may come at the set-point rate: the first three, then at most one a second,
// each with the running count.
function emitLimited(key, obj) {
  const now = nowS();
  const s = limited.get(key) ?? { count: 0, last: -Infinity };
  s.count++;
  if (s.count <= 3 || now - s.last >= 1) {
    emit({ ...obj, count: s.count });
    s.last = now;
  }
  limited.set(key, s);
}

function mulberry32(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}
const rand = mulberry32(opt.seed);
function gauss(sigma) {
  const u = Math.max(rand(), 1e-12);
  return sigma * Math.sqrt(-2 * Math.log(u)) * Math.cos(2 * Math.PI * rand());
}

// ---------------------------------------------------------------- vector / quaternion maths
const clamp = (x, lo, hi) => Math.min(hi, Math.max(lo, x));
const wrapPi = (a) => Math.atan2(Math.sin(a), Math.cos(a));
function qmul(a, b) {
  return [
    a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
    a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
    a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
    a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
  ];
}
const qconj = (q) => [q[0], -q[1], -q[2], -q[3]];
function qnorm(q) {
  const n = Math.hypot(q[0], q[1], q[2], q[3]);
  return n > 1e-9 ? q.map((c) => c / n) : [1, 0, 0, 0];
}
function qexp(w, dt) {
  // Rotation by body rate w (rad/s) for dt seconds.
  const a = Math.hypot(w[0], w[1], w[2]) * dt;
  if (a < 1e-12) return [1, 0, 0, 0];
  const s = Math.sin(a / 2) / (a / dt);
  return [Math.cos(a / 2), w[0] * s, w[1] * s, w[2] * s];
}
// Rotation matrix (body -> NED) of q, rows.
function qToR(q) {
  const [w, x, y, z] = q;
  return [
    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
  ];
}
const mulRv = (R, v) => [0, 1, 2].map((i) => R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2]);
const mulRTv = (R, v) => [0, 1, 2].map((i) => R[0][i] * v[0] + R[1][i] * v[1] + R[2][i] * v[2]);
function qToEuler(q) {
  const [w, x, y, z] = q;
  return {
    roll: Math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
    pitch: Math.asin(clamp(2 * (w * y - z * x), -1, 1)),
    yaw: Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)),
  };
}
function qFromEuler(roll, pitch, yaw) {
  const cr = Math.cos(roll / 2), sr = Math.sin(roll / 2);
  const cp = Math.cos(pitch / 2), sp = Math.sin(pitch / 2);
  const cy = Math.cos(yaw / 2), sy = Math.sin(yaw / 2);
  return [
    cr * cp * cy + sr * sp * sy,
    sr * cp * cy - cr * sp * sy,
    cr * sp * cy + sr * cp * sy,
    cr * cp * sy - sr * sp * cy,
  ];
}
// Quaternion of the rotation whose columns are the body axes b1, b2, b3 in NED.
function qFromAxes(b1, b2, b3) {
  const m00 = b1[0], m01 = b2[0], m02 = b3[0];
  const m10 = b1[1], m11 = b2[1], m12 = b3[1];
  const m20 = b1[2], m21 = b2[2], m22 = b3[2];
  const tr = m00 + m11 + m22;
  let q;
  if (tr > 0) {
    const s = Math.sqrt(tr + 1) * 2;
    q = [0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s];
  } else if (m00 > m11 && m00 > m22) {
    const s = Math.sqrt(1 + m00 - m11 - m22) * 2;
    q = [(m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s];
  } else if (m11 > m22) {
    const s = Math.sqrt(1 + m11 - m00 - m22) * 2;
    q = [(m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s];
  } else {
    const s = Math.sqrt(1 + m22 - m00 - m11) * 2;
    q = [(m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s];
  }
  return qnorm(q);
}
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
function vnorm(v) {
  const n = Math.hypot(...v);
  return n > 1e-9 ? v.map((c) => c / n) : [0, 0, 0];
}
const level = (yaw) => qFromEuler(0, 0, yaw);
const finite = (x) => typeof x === "number" && Number.isFinite(x);

// ---------------------------------------------------------------- modes
const PX4_MODES = {
  MANUAL: { main: 1, sub: 0, kind: "manual", armable: true, flags: 64 | 16 },
  ALTCTL: { main: 2, sub: 0, kind: "althold", armable: true, flags: 64 | 16, rc: true },
  POSCTL: { main: 3, sub: 0, kind: "poshold", armable: true, flags: 64 | 16 | 8, rc: true, position: true },
  "AUTO.LOITER": { main: 4, sub: 3, kind: "poshold", armable: true, flags: 4 | 16 | 8, position: true },
  "AUTO.LAND": { main: 4, sub: 6, kind: "land", armable: false, flags: 4 | 16 | 8 },
  OFFBOARD: { main: 6, sub: 0, kind: "offboard", armable: true, flags: 4 | 16 | 8 },
  STABILIZED: { main: 7, sub: 0, kind: "manual", armable: true, flags: 64 | 16, rc: true },
};
const PX4_ALIASES = { POSITION: "POSCTL", ALTITUDE: "ALTCTL", HOLD: "AUTO.LOITER", LOITER: "AUTO.LOITER", LAND: "AUTO.LAND", STABILIZE: "STABILIZED" };
const ARDU_MODES = {
  STABILIZE: { num: 0, kind: "manual", armable: true, guidedFlag: false },
  ALT_HOLD: { num: 2, kind: "althold", armable: true, guidedFlag: false },
  GUIDED: { num: 4, kind: "guided", armable: true, guidedFlag: true, position: true },
  LOITER: { num: 5, kind: "poshold", armable: true, guidedFlag: true, position: true },
  LAND: { num: 9, kind: "land", armable: false, guidedFlag: false },
  GUIDED_NOGPS: { num: 20, kind: "guided", armable: true, guidedFlag: false },
};
// ArduCopter mode numbers that exist but are not emulated.
const ARDU_OTHER_MODES = new Set([1, 3, 6, 7, 11, 13, 14, 15, 16, 17, 18, 19, 21, 22, 23, 24, 25, 26, 27, 28, 29]);
const MODES = PX4 ? PX4_MODES : ARDU_MODES;
const customModeOf = (name) => (PX4 ? ((MODES[name].main << 16) | (MODES[name].sub << 24)) >>> 0 : MODES[name].num);
function modeByPx4(main, sub) {
  for (const [n, m] of Object.entries(PX4_MODES)) {
    if (m.main === main && (main !== 4 || m.sub === sub)) return n;
  }
  return null;
}
function modeByArdu(num) {
  for (const [n, m] of Object.entries(ARDU_MODES)) if (m.num === num) return n;
  return null;
}
function canonicalMode(name) {
  if (typeof name !== "string") return null;
  const up = name.toUpperCase();
  if (MODES[up]) return up;
  if (PX4 && PX4_ALIASES[up]) return PX4_ALIASES[up];
  return null;
}

// ---------------------------------------------------------------- parameters
// PX4 encodes integer parameters byte-wise in PARAM_VALUE.param_value, ArduPilot casts them.
const P = common.MavParamType;
const params = PX4
  ? {
      COM_OF_LOSS_T: { type: P.REAL32, get: () => opt.ofLossT, set: (v) => (opt.ofLossT = Math.max(0.05, v)) },
      COM_OBL_RC_ACT: { type: P.INT32, get: () => opt.oblRcAct, set: (v) => (opt.oblRcAct = Math.round(v)) },
      COM_DISARM_LAND: { type: P.REAL32, get: () => opt.disarmLand, set: (v) => (opt.disarmLand = v) },
      COM_DISARM_PRFLT: { type: P.REAL32, get: () => opt.disarmPreflight, set: (v) => (opt.disarmPreflight = v) },
      MPC_THR_HOVER: { type: P.REAL32, get: () => opt.hoverThrust, set: null },
      MPC_LAND_SPEED: { type: P.REAL32, get: () => 0.7, set: null },
    }
  : {
      GUID_TIMEOUT: { type: P.REAL32, get: () => opt.guidTimeout, set: (v) => (opt.guidTimeout = Math.max(0.1, v)) },
      GUID_OPTIONS: { type: P.INT32, get: () => opt.guidOptions, set: (v) => (opt.guidOptions = Math.round(v)) },
      DISARM_DELAY: { type: P.INT8, get: () => opt.disarmDelay, set: (v) => (opt.disarmDelay = Math.round(v)) },
      MOT_THST_HOVER: { type: P.REAL32, get: () => opt.hoverThrust, set: null },
      WPNAV_SPEED_UP: { type: P.REAL32, get: () => 250, set: null },
      WPNAV_SPEED_DN: { type: P.REAL32, get: () => 150, set: null },
      LAND_SPEED: { type: P.REAL32, get: () => 50, set: null },
    };
const paramNames = Object.keys(params);
function encodeParam(p) {
  const v = p.get();
  if (p.type === P.REAL32 || !PX4) return v;
  const b = Buffer.alloc(4);
  b.writeInt32LE(v | 0, 0);
  return b.readFloatLE(0);
}
function decodeParam(p, f) {
  if (p.type === P.REAL32 || !PX4) return f;
  const b = Buffer.alloc(4);
  b.writeFloatLE(f, 0);
  return b.readInt32LE(0);
}

// ---------------------------------------------------------------- vehicle state
const st = {
  mode: PX4 ? "MANUAL" : "STABILIZE",
  armed: false,
  armTime: 0,
  tookOff: false,
  refuseArm: null,
  // physics (NED, body FRD; q body -> NED)
  p: [0, 0, 0],
  v: [0, 0, 0],
  q: [1, 0, 0, 0],
  w: [0, 0, 0],
  thrust: 0,
  specificForce: [0, 0, -G],
  grounded: true,
  contactSince: 0,
  landed: true,
  landedSince: 0,
  liftoffTime: null,
  landedState: 1,
  battery: 16.8,
  // estimate
  vision: null, // { p: [x,y,z], t }
  estimateValid: false,
  // mode controller state
  holdPos: null,
  holdYaw: 0,
  // PX4 offboard set-point (stored whatever the mode)
  sp: null,
  // set-point stream (both)
  spFirst: null,
  spLast: null,
  spLostEmitted: true,
  yawInt: 0, // --yaw-rate-integrates: the integrated yaw target
  // ArduPilot guided
  guided: null,
  // link
  muteUntil: 0,
  peer: opt.agentAddr ? { address: opt.agentAddr.host, port: opt.agentAddr.port } : null,
  peerKey: null,
  peerHeartbeatLast: null,
};

function estimate(now) {
  if (!st.vision || now - st.vision.t > VISION_TIMEOUT) return null;
  const dt = now - st.vision.t;
  return { p: st.vision.p.map((c, i) => c + st.v[i] * dt), v: st.v.slice() };
}
const yawOf = (q) => qToEuler(q).yaw;

function streamEstablished(now) {
  return st.spLast !== null && now - st.spLast < 0.5 && now - st.spFirst > 1.0;
}
function touchStream(now) {
  if (st.spLast === null || now - st.spLast >= 0.5) {
    st.spFirst = now;
    st.yawInt = yawOf(st.q);
    emit({ event: "setpoint_stream_started" });
  }
  st.spLast = now;
  st.spLostEmitted = false;
}

// ---------------------------------------------------------------- mode changes
function enterMode(name, reason, extra = {}) {
  const prev = st.mode;
  if (prev === name) return;
  const now = nowS();
  const est = estimate(now);
  st.mode = name;
  st.holdYaw = yawOf(st.q);
  const kind = MODES[name].kind;
  st.holdPos = (kind === "poshold" || kind === "land" || kind === "guided") && est ? est.p.slice() : null;
  if (!PX4 && kind === "guided") {
    // ArduPilot: GUIDED starts holding position, GUIDED_NOGPS level with zero climb;
    // set-points from before the mode change are not used.
    st.guided = name === "GUIDED"
      ? { sub: "pos", pos: st.holdPos, vel: null, acc: null, yaw: st.holdYaw, yawRate: null, t: now }
      : { sub: "angle", q: level(st.holdYaw), rates: [0, 0, 0], thrust: null, climb: 0, t: -Infinity };
  }
  emit({ event: "mode", mode: name, previous: prev, custom_mode: customModeOf(name), reason, ...extra });
}

// The mode a failsafe ends in, walking PX4's fallback chain from where `action` starts.
function px4FailsafeMode(start, now) {
  const chain = ["POSCTL", "ALTCTL", "STABILIZED", "AUTO.LOITER", "AUTO.LAND"];
  const est = estimate(now) !== null;
  const can = { POSCTL: est && opt.rc, ALTCTL: opt.rc, STABILIZED: opt.rc, "AUTO.LOITER": est, "AUTO.LAND": true };
  for (let i = chain.indexOf(start); i < chain.length; i++) if (can[chain[i]]) return chain[i];
  return "AUTO.LAND";
}
function px4OblStart() {
  // COM_OBL_RC_ACT: 0 Position, 1 Altitude, 2 Stabilized, 3 Return (not emulated: Land),
  // 4 Land, 5 Hold, 6 Terminate / 7 Disarm (not emulated: Land).
  return ({ 0: "POSCTL", 1: "ALTCTL", 2: "STABILIZED", 5: "AUTO.LOITER" })[opt.oblRcAct] ?? "AUTO.LAND";
}
const PX4_NAMES = { POSCTL: "Position", ALTCTL: "Altitude", STABILIZED: "Stabilized", "AUTO.LOITER": "Hold", "AUTO.LAND": "Land", OFFBOARD: "Offboard", MANUAL: "Manual" };

// Checks for switching to `name`; returns null (allowed) or { result, text }.
function modeRefusal(name, now) {
  const m = MODES[name];
  const est = estimate(now) !== null;
  if (PX4) {
    if (name === "OFFBOARD") {
      if (!streamEstablished(now)) return { result: 1, text: "Offboard mode rejected: no offboard signal" };
      if (st.sp && st.sp.kind === "position" && !est) return { result: 1, text: "Offboard mode rejected: no local position" };
    }
    if (m.position && !est) return { result: 1, text: `${PX4_NAMES[name]} mode rejected: no local position` };
    if (m.rc && !opt.rc) return { result: 1, text: `${PX4_NAMES[name]} mode rejected: no RC` };
    return null;
  }
  if (m.position && !est) return { result: 4, text: `Mode change to ${name} failed: requires position` };
  return null;
}

// A mode switch from a command, SET_MODE or the pilot. Returns the MAV_RESULT.
function requestMode(name, source) {
  const now = nowS();
  if (st.mode === name) return 0;
  let target = name;
  let refusal = modeRefusal(name, now);
  // PX4: a mode picked on the RC switch that cannot run falls back (Position -> Altitude -> ...).
  if (refusal && PX4 && source === "pilot" && (name === "POSCTL" || name === "ALTCTL")) {
    target = px4FailsafeMode(name, now);
    refusal = null;
  }
  if (refusal) {
    statusText(PX4 ? 2 : 4, refusal.text);
    emit({ event: "refused", what: "mode", mode: name, source, result: resultName(refusal.result), reason: refusal.text });
    return refusal.result;
  }
  enterMode(target, source, target !== name ? { requested: name } : {});
  return 0;
}

// ---------------------------------------------------------------- arming
function doArm(forceParam) {
  const now = nowS();
  const fail = PX4 ? 2 : 4; // PX4: DENIED; ArduPilot: FAILED
  if (st.armed) return 0;
  const refuse = (text) => {
    statusText(2, text);
    emit({ event: "refused", what: "arm", result: resultName(fail), reason: text });
    return fail;
  };
  const forced = !PX4 && Math.round(forceParam) === ARDU_FORCE_ARM_MAGIC;
  if (st.refuseArm !== null && !forced) return refuse(st.refuseArm);
  const m = MODES[st.mode];
  if (!m.armable) return refuse(PX4 ? `Arming denied: not possible in ${PX4_NAMES[st.mode]} mode` : "Arm: Mode not armable");
  if (PX4 && st.mode === "OFFBOARD" && !streamEstablished(now)) return refuse("Arming denied: no offboard signal");
  if (m.position && !estimate(now) && !forced) return refuse(PX4 ? "Arming denied: no local position" : "PreArm: Need Position Estimate");
  st.armed = true;
  st.armTime = now;
  st.tookOff = false;
  st.landedSince = now;
  statusText(6, PX4 ? "Armed by external command" : "Arming motors");
  emit({ event: "armed", mode: st.mode, forced });
  return 0;
}

function disarm(reason, text) {
  if (!st.armed) return;
  st.armed = false;
  if (text) statusText(6, text);
  emit({ event: "disarmed", reason, mode: st.mode, landed: st.landed, z: round3(st.p[2]) });
}

function doDisarm(forceParam) {
  if (!st.armed) return 0;
  const forced = Math.round(forceParam) === FORCE_DISARM_MAGIC;
  if (!st.landed && !forced) {
    const text = "Disarming denied: not landed";
    if (PX4) statusText(2, text);
    emit({ event: "refused", what: "disarm", result: resultName(PX4 ? 2 : 4), reason: text });
    return PX4 ? 2 : 4;
  }
  disarm(forced ? "forced" : "command", PX4 ? "Disarmed by external command" : "Disarming motors");
  return 0;
}

// ---------------------------------------------------------------- controllers
// Attitude and normalised thrust for a desired acceleration (NED) and yaw.
function thrustFromAccel(a, yaw) {
  const maxTilt = (35 * Math.PI) / 180;
  let f = [a[0], a[1], a[2] - G]; // = R * (0, 0, -thrust_acc)
  if (f[2] > -0.1 * G) f[2] = -0.1 * G;
  const h = Math.hypot(f[0], f[1]);
  const hmax = -f[2] * Math.tan(maxTilt);
  if (h > hmax) f = [(f[0] * hmax) / h, (f[1] * hmax) / h, f[2]];
  const b3 = vnorm(f.map((c) => -c));
  const xc = [Math.cos(yaw), Math.sin(yaw), 0];
  const b2 = vnorm(cross(b3, xc));
  const b1 = cross(b2, b3);
  return { q: qFromAxes(b1, b2, b3), thrust: clamp((Math.hypot(...f) / G) * opt.hoverThrust, 0, 1) };
}

// Thrust that drives the vertical speed (NED, + down) to vzSp with the current tilt.
function climbThrust(vzSp) {
  const az = 3.0 * (vzSp - st.v[2]);
  const r22 = Math.max(0.3, qToR(st.q)[2][2]);
  return clamp((opt.hoverThrust * (G - clamp(az, -5, 5))) / G / r22, 0, 1);
}

// Cascaded position/velocity loop on the estimate. t: { pos:[3|null], vel:[3|null], acc:[3|null] }.
function positionControl(t, yaw, est) {
  const vSp = [0, 0, 0];
  for (let i = 0; i < 3; i++) {
    if (t.pos && finite(t.pos[i])) vSp[i] += 1.0 * (t.pos[i] - est.p[i]);
    if (t.vel && finite(t.vel[i])) vSp[i] += t.vel[i];
  }
  const h = Math.hypot(vSp[0], vSp[1]);
  if (h > 2.0) { vSp[0] *= 2.0 / h; vSp[1] *= 2.0 / h; }
  vSp[2] = clamp(vSp[2], -1.5, 1.0);
  const a = [0, 1, 2].map((i) => (i < 2 ? 2.0 : 3.0) * (vSp[i] - est.v[i]) + (t.acc && finite(t.acc[i]) ? t.acc[i] : 0));
  return thrustFromAccel(a, yaw);
}

// One control step: { q: set-point attitude, ff: feed-forward body rates, thrust }.
function control(now, dt) {
  const kind = MODES[st.mode].kind;
  const est = estimate(now);
  const hold = (yaw) => ({ q: level(yaw), ff: [0, 0, 0], thrust: climbThrust(0) });
  switch (kind) {
    case "manual":
      // The pilot keeps the sticks centred: level, hover throttle.
      return { q: level(st.holdYaw), ff: [0, 0, 0], thrust: opt.hoverThrust };
    case "althold":
      return hold(st.holdYaw);
    case "poshold":
      if (!est || !st.holdPos) return hold(st.holdYaw);
      return { ...positionControl({ pos: st.holdPos }, st.holdYaw, est), ff: [0, 0, 0] };
    case "land": {
      const speed = PX4 ? 0.7 : 0.5;
      if (est && st.holdPos) {
        const c = positionControl({ pos: [st.holdPos[0], st.holdPos[1], NaN], vel: [0, 0, speed] }, st.holdYaw, est);
        return { ...c, ff: [0, 0, 0] };
      }
      return { q: level(st.holdYaw), ff: [0, 0, 0], thrust: climbThrust(speed) };
    }
    case "offboard":
      return px4Offboard(now, dt, est);
    case "guided":
      return arduGuided(now, dt, est);
  }
  return hold(st.holdYaw);
}

// --yaw-rate-integrates: roll and pitch of q, yaw integrated from the yaw rate.
function integratedYawTarget(q, rates, dt) {
  st.yawInt = wrapPi(st.yawInt + rates[2] * dt);
  const e = qToEuler(q);
  return qFromEuler(e.roll, e.pitch, st.yawInt);
}

function px4Offboard(now, dt, est) {
  const sp = st.sp;
  if (!sp) return { q: level(st.holdYaw), ff: [0, 0, 0], thrust: climbThrust(0) };
  if (sp.kind === "attitude") {
    if (sp.q && opt.yawRateIntegrates && sp.yawRateUsed) return { q: integratedYawTarget(sp.q, sp.rates, dt), ff: sp.rates, thrust: sp.thrust };
    return { q: sp.q ?? st.q, ff: sp.rates, thrust: sp.thrust };
  }
  if (!est) return { q: level(st.holdYaw), ff: [0, 0, 0], thrust: climbThrust(0) };
  return { ...positionControl(sp, setpointYaw(sp, dt), est), ff: [0, 0, 0] };
}

// Yaw of a position set-point: its yaw, else its yaw rate integrated, else the yaw held.
function setpointYaw(sp, dt) {
  if (finite(sp.yaw)) return sp.yaw;
  if (sp.yawInt === undefined) sp.yawInt = st.holdYaw;
  if (finite(sp.yawRate)) sp.yawInt = wrapPi(sp.yawInt + sp.yawRate * dt);
  return sp.yawInt;
}

function arduGuided(now, dt, est) {
  const g = st.guided;
  if (g.sub === "angle") {
    if (now - g.t > opt.guidTimeout) {
      // GUID_TIMEOUT: level, yaw held, zero climb rate.
      if (!g.timedOut) {
        g.timedOut = true;
        g.timeoutYaw = yawOf(st.q);
      }
      return { q: level(g.timeoutYaw), ff: [0, 0, 0], thrust: climbThrust(0) };
    }
    // The target quaternion turns with the body rates (input_quaternion), which are also
    // feed-forward; a zero quaternion means rate control from the current attitude.
    if (g.q === null) {
      return { q: st.q, ff: g.rates, thrust: g.thrust ?? climbThrust(g.climb) };
    }
    if (opt.yawRateIntegrates && g.yawRateUsed) return { q: integratedYawTarget(g.q, g.rates, dt), ff: g.rates, thrust: g.thrust ?? climbThrust(g.climb) };
    g.q = qnorm(qmul(g.q, qexp(g.rates, dt)));
    return { q: g.q, ff: g.rates, thrust: g.thrust ?? climbThrust(g.climb) };
  }
  // Position / velocity / acceleration targets (GUIDED only, needs the estimate).
  if (!est) return { q: level(st.holdYaw), ff: [0, 0, 0], thrust: climbThrust(0) };
  let t = g;
  if ((g.vel || g.acc) && now - g.t > opt.guidTimeout) {
    if (!g.timedOut) {
      g.timedOut = true;
      g.stopPos = est.p.slice();
    }
    t = { pos: g.pos ?? g.stopPos, vel: null, acc: null, yaw: g.yaw, yawRate: null };
  }
  return { ...positionControl(t, setpointYaw(g, dt), est), ff: [0, 0, 0] };
}

// ---------------------------------------------------------------- physics
let steps = 0;
function physicsStep(now) {
  // Motors stopped when disarmed: no thrust and no attitude control.
  const c = st.armed ? control(now, DT) : { q: st.q, ff: [0, 0, 0], thrust: 0 };
  const thrust = st.armed && finite(c.thrust) ? clamp(c.thrust, 0, 1) : 0;
  st.thrust = thrust;
  const R0 = qToR(st.q);
  const thrustAcc = (thrust / opt.hoverThrust) * G;
  const lifting = thrustAcc * R0[2][2] > G + 1e-6;
  const onFloor = st.p[2] >= -1e-4;
  const vOld = st.v.slice();
  if (onFloor && !lifting) {
    // Resting on the floor: level (yaw kept), at rest.
    if (!st.grounded) st.contactSince = now;
    st.grounded = true;
    st.q = level(yawOf(st.q));
    st.w = [0, 0, 0];
    st.v = [0, 0, 0];
    st.p[2] = 0;
  } else {
    st.grounded = false;
    // Attitude: first order towards the set-point plus feed-forward rates.
    let qe = qmul(qconj(st.q), qnorm(c.q));
    if (qe[0] < 0) qe = qe.map((x) => -x);
    const w = [0, 1, 2].map((i) => (2 / TAU_ATT) * qe[i + 1] + (finite(c.ff[i]) ? c.ff[i] : 0));
    st.w = w;
    st.q = qnorm(qmul(st.q, qexp(w, DT)));
    const R = qToR(st.q);
    const fThrust = mulRv(R, [0, 0, -thrustAcc]);
    const a = [0, 1, 2].map((i) => fThrust[i] + (i === 2 ? G : 0) - DRAG * st.v[i]);
    for (let i = 0; i < 3; i++) st.v[i] += a[i] * DT;
    for (let i = 0; i < 3; i++) st.p[i] += st.v[i] * DT;
    if (st.p[2] > 0) {
      st.p[2] = 0;
      if (st.v[2] > 0) st.v[2] = 0;
    }
  }
  const aTrue = [0, 1, 2].map((i) => (st.v[i] - vOld[i]) / DT);
  st.specificForce = mulRTv(qToR(st.q), [aTrue[0], aTrue[1], aTrue[2] - G]);
  // Battery: slow drain, faster with thrust.
  st.battery = Math.max(13.0, st.battery - DT * (0.0005 + 0.01 * (thrust / opt.hoverThrust)));
  steps++;
}

// ---------------------------------------------------------------- link: framing, signing
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY, ...standard.REGISTRY };
const proto = new MavLinkProtocolV2(SYSID, COMPID, opt.key ? MavLinkProtocolV2.IFLAG_SIGNED : 0);
let seq = 0;
let lastSignTs = 0;
function signTimestamp() {
  // 10 us units since 2015-01-01, strictly increasing on our stream.
  const ts = Math.floor((Date.now() - MavLinkProtocolV2.SIGNATURE_START_TIME) * 100);
  lastSignTs = Math.max(ts, lastSignTs + 1);
  return lastSignTs;
}
const sock = dgram.createSocket(opt.listenAddr.host.includes(":") ? "udp6" : "udp4");
let sentCount = 0;
function send(msg) {
  if (!st.peer || nowS() < st.muteUntil) return;
  let buf = proto.serialize(msg, seq);
  seq = (seq + 1) & 255;
  if (opt.key) {
    buf = proto.sign(buf, SIGNING_LINK_ID, opt.key);
    const sig = new MavLinkPacketSignature(buf);
    sig.timestamp = signTimestamp();
    sig.signature = sig.calculate(opt.key);
  }
  sentCount++;
  sock.send(buf, st.peer.port, st.peer.address);
}

const SEVERITY = ["EMERGENCY", "ALERT", "CRITICAL", "ERROR", "WARNING", "NOTICE", "INFO", "DEBUG"];
let statusTextId = 0;
function statusText(severity, text) {
  emit({ event: "statustext", severity: SEVERITY[severity], text });
  // MAVLink 2: texts longer than 50 characters go in chunks with a common id.
  const chunks = [];
  for (let i = 0; i < text.length; i += 50) chunks.push(text.slice(i, i + 50));
  if (chunks.length === 0) chunks.push("");
  if (chunks.length > 1 && text.length % 50 === 0) chunks.push("");
  const id = chunks.length > 1 ? (statusTextId = (statusTextId % 65535) + 1) : 0;
  chunks.forEach((chunk, i) => {
    const m = new common.StatusText();
    m.severity = severity;
    m.text = chunk;
    m.id = id;
    m.chunkSeq = i;
    send(m);
  });
}

const RESULT_NAMES = ["ACCEPTED", "TEMPORARILY_REJECTED", "DENIED", "UNSUPPORTED", "FAILED", "IN_PROGRESS", "CANCELLED"];
const resultName = (r) => RESULT_NAMES[r] ?? String(r);

// ---------------------------------------------------------------- telemetry
function sendHeartbeat() {
  const m = new minimal.Heartbeat();
  m.type = minimal.MavType.QUADROTOR;
  m.autopilot = PX4 ? minimal.MavAutopilot.PX4 : minimal.MavAutopilot.ARDUPILOTMEGA;
  let base = minimal.MavModeFlag.CUSTOM_MODE_ENABLED;
  if (PX4) base |= MODES[st.mode].flags;
  else base |= 16 | 64 | (MODES[st.mode].guidedFlag ? 8 : 0);
  if (st.armed) base |= minimal.MavModeFlag.SAFETY_ARMED;
  m.baseMode = base;
  m.customMode = customModeOf(st.mode);
  m.systemStatus = st.armed ? minimal.MavState.ACTIVE : minimal.MavState.STANDBY;
  m.mavlinkVersion = 3;
  send(m);
}
function sendAttitude() {
  const e = qToEuler(st.q);
  const a = new common.Attitude();
  Object.assign(a, { timeBootMs: bootMs(), roll: e.roll, pitch: e.pitch, yaw: e.yaw, rollspeed: st.w[0], pitchspeed: st.w[1], yawspeed: st.w[2] });
  send(a);
}
function sendAttitudeQuaternion() {
  const a = new common.AttitudeQuaternion();
  Object.assign(a, { timeBootMs: bootMs(), q1: st.q[0], q2: st.q[1], q3: st.q[2], q4: st.q[3], rollspeed: st.w[0], pitchspeed: st.w[1], yawspeed: st.w[2], reprOffsetQ: [] });
  send(a);
}
const MAG_NED = [0.21, 0.01, 0.42]; // gauss
function sendHighresImu() {
  const R = qToR(st.q);
  const mag = mulRTv(R, MAG_NED);
  const m = new common.HighresImu();
  Object.assign(m, {
    timeUsec: BigInt(Math.floor(nowS() * 1e6)),
    xacc: st.specificForce[0] + gauss(0.05),
    yacc: st.specificForce[1] + gauss(0.05),
    zacc: st.specificForce[2] + gauss(0.05),
    xgyro: st.w[0] + gauss(0.003),
    ygyro: st.w[1] + gauss(0.003),
    zgyro: st.w[2] + gauss(0.003),
    xmag: mag[0] + gauss(0.002),
    ymag: mag[1] + gauss(0.002),
    zmag: mag[2] + gauss(0.002),
    absPressure: 1013.25 + 0.12 * st.p[2] + gauss(0.01),
    diffPressure: 0,
    pressureAlt: -st.p[2] + gauss(0.05),
    temperature: 25,
    fieldsUpdated: 0x1fff,
    id: 0,
  });
  send(m);
}
function sendLocalPosition() {
  const m = new common.LocalPositionNed();
  Object.assign(m, { timeBootMs: bootMs(), x: st.p[0], y: st.p[1], z: st.p[2], vx: st.v[0], vy: st.v[1], vz: st.v[2] });
  send(m);
}
let crcErrors = 0;
function sendSysStatus() {
  const S = common.MavSysStatusSensor;
  const present = S.SENSOR_3D_GYRO | S.SENSOR_3D_ACCEL | S.SENSOR_3D_MAG | S.SENSOR_ABSOLUTE_PRESSURE |
    S.SENSOR_VISION_POSITION | S.SENSOR_ANGULAR_RATE_CONTROL | S.SENSOR_ATTITUDE_STABILIZATION |
    S.SENSOR_Z_ALTITUDE_CONTROL | S.SENSOR_XY_POSITION_CONTROL | S.SENSOR_MOTOR_OUTPUTS |
    S.SENSOR_BATTERY | S.PREARM_CHECK;
  let health = present;
  if (!st.estimateValid) health &= ~S.SENSOR_VISION_POSITION;
  if (st.refuseArm !== null) health &= ~S.PREARM_CHECK;
  const m = new common.SysStatus();
  Object.assign(m, {
    onboardControlSensorsPresent: present >>> 0,
    onboardControlSensorsEnabled: present >>> 0,
    onboardControlSensorsHealth: health >>> 0,
    load: 250,
    voltageBattery: Math.round(st.battery * 1000),
    currentBattery: st.armed ? Math.round(1500 * (st.thrust / opt.hoverThrust)) : 50,
    dropRateComm: 0,
    errorsComm: Math.min(crcErrors, 65535),
    errorsCount1: 0,
    errorsCount2: 0,
    errorsCount3: 0,
    errorsCount4: 0,
    batteryRemaining: Math.round(clamp((st.battery - 14.0) / (16.8 - 14.0), 0, 1) * 100),
    onboardControlSensorsPresentExtended: 0,
    onboardControlSensorsEnabledExtended: 0,
    onboardControlSensorsHealthExtended: 0,
  });
  send(m);
}
function sendExtendedSysState() {
  const m = new common.ExtendedSysState();
  m.vtolState = 0;
  m.landedState = st.landedState;
  send(m);
}
function sendAutopilotVersion() {
  const C = standard.MavProtocolCapability;
  const m = new standard.AutopilotVersion();
  const caps = C.MAVLINK2 | C.SET_ATTITUDE_TARGET | C.SET_POSITION_TARGET_LOCAL_NED | C.COMMAND_INT |
    C.PARAM_FLOAT | (PX4 ? C.PARAM_ENCODE_BYTEWISE : C.PARAM_ENCODE_C_CAST);
  Object.assign(m, {
    capabilities: BigInt(caps),
    uid: 0x5049_4e47_0000_0000n + BigInt(SYSID),
    // major << 24 | minor << 16 | patch << 8 | FIRMWARE_VERSION_TYPE_OFFICIAL
    flightSwVersion: PX4 ? ((1 << 24) | (14 << 16) | (0 << 8) | 255) >>> 0 : ((4 << 24) | (5 << 16) | (0 << 8) | 255) >>> 0,
    middlewareSwVersion: 0,
    osSwVersion: 0,
    boardVersion: 0,
    vendorId: 0,
    productId: 0,
    flightCustomVersion: [],
    middlewareCustomVersion: [],
    osCustomVersion: [],
    uid2: [],
  });
  send(m);
}
function sendParam(name) {
  const p = params[name];
  const m = new common.ParamValue();
  Object.assign(m, { paramId: name, paramValue: encodeParam(p), paramType: p.type, paramCount: paramNames.length, paramIndex: paramNames.indexOf(name) });
  send(m);
}

// Streams (msgid -> interval s, sender); MAV_CMD_SET_MESSAGE_INTERVAL changes them.
const streams = new Map([
  [0, { name: "HEARTBEAT", interval: 1.0, fn: sendHeartbeat }],
  [1, { name: "SYS_STATUS", interval: 1.0, fn: sendSysStatus }],
  [30, { name: "ATTITUDE", interval: 1 / 50, fn: sendAttitude }],
  [31, { name: "ATTITUDE_QUATERNION", interval: 1 / 50, fn: sendAttitudeQuaternion }],
  [32, { name: "LOCAL_POSITION_NED", interval: 1 / 30, fn: sendLocalPosition }],
  [105, { name: "HIGHRES_IMU", interval: 1 / 50, fn: sendHighresImu }],
  [245, { name: "EXTENDED_SYS_STATE", interval: 1 / 5, fn: sendExtendedSysState }],
]);
for (const s of streams.values()) {
  s.defaultInterval = s.interval;
  s.next = 0;
}
const ONE_SHOT = new Map([...[...streams].map(([id, s]) => [id, s.fn]), [148, sendAutopilotVersion]]);

// ---------------------------------------------------------------- incoming messages
function addressed(targetSystem, targetComponent) {
  return (targetSystem === SYSID || targetSystem === 0) && (targetComponent === undefined || targetComponent === COMPID || targetComponent === 0);
}
function ignored(msgName, reason) {
  emitLimited(`ignored:${msgName}:${reason}`, { event: "ignored", msg: msgName, reason });
}

function onSetAttitudeTarget(m, now) {
  if (!addressed(m.targetSystem, m.targetComponent)) return ignored("SET_ATTITUDE_TARGET", "not addressed to us");
  const tm = m.typeMask;
  const rates = [m.bodyRollRate, m.bodyPitchRate, m.bodyYawRate].map((r, i) => ((tm & (1 << i)) || !finite(r) ? 0 : r));
  const qIn = m.q ?? [1, 0, 0, 0];
  const qZero = Math.hypot(...qIn) < 1e-6;
  if (PX4) {
    const attIgnored = (tm & 128) !== 0;
    const allRatesIgnored = (tm & 7) === 7;
    if (attIgnored && allRatesIgnored) return ignored("SET_ATTITUDE_TARGET", "attitude and rates ignored");
    if (!attIgnored && qZero) return ignored("SET_ATTITUDE_TARGET", "zero quaternion");
    const prevThrust = st.sp && st.sp.kind === "attitude" ? st.sp.thrust : 0;
    st.sp = {
      kind: "attitude",
      q: attIgnored ? null : qnorm(qIn),
      rates,
      thrust: tm & 64 || !finite(m.thrust) ? prevThrust : clamp(m.thrust, 0, 1),
      yawRateUsed: (tm & 4) === 0,
    };
    touchStream(now);
    return;
  }
  if (tm & (64 | 128)) return ignored("SET_ATTITUDE_TARGET", "attitude or thrust ignored in type_mask");
  if (MODES[st.mode].kind !== "guided") return ignored("SET_ATTITUDE_TARGET", `not in GUIDED/GUIDED_NOGPS (${st.mode})`);
  touchStream(now);
  const useThrust = (opt.guidOptions & 8) !== 0;
  let thrust = null;
  let climb = 0;
  if (!finite(m.thrust)) return ignored("SET_ATTITUDE_TARGET", "thrust not finite");
  if (useThrust) thrust = clamp(m.thrust, 0, 1);
  else {
    const t = clamp(m.thrust, 0, 1);
    // climb rate in m/s, up positive; our climbThrust wants NED (+ down)
    const up = t >= 0.5 ? (t - 0.5) * 2 * 2.5 : -(0.5 - t) * 2 * 1.5;
    climb = -up;
  }
  st.guided = { sub: "angle", q: qZero ? null : qnorm(qIn), rates, thrust, climb, t: now, yawRateUsed: (tm & 4) === 0 };
}

function onSetPositionTarget(m, now) {
  if (!addressed(m.targetSystem, m.targetComponent)) return ignored("SET_POSITION_TARGET_LOCAL_NED", "not addressed to us");
  if (m.coordinateFrame !== common.MavFrame.LOCAL_NED) return ignored("SET_POSITION_TARGET_LOCAL_NED", `frame ${m.coordinateFrame} not emulated (LOCAL_NED only)`);
  const tm = m.typeMask;
  const pick = (vals, bit0) => {
    const r = vals.map((x, i) => ((tm & (bit0 << i)) || !finite(x) ? NaN : x));
    return r.some(finite) ? r : null;
  };
  const t = {
    kind: "position",
    pos: pick([m.x, m.y, m.z], 1),
    vel: pick([m.vx, m.vy, m.vz], 8),
    acc: pick([m.afx, m.afy, m.afz], 64),
    yaw: tm & 1024 ? null : finite(m.yaw) ? m.yaw : null,
    yawRate: tm & 2048 ? null : finite(m.yawRate) ? m.yawRate : null,
  };
  if (!t.pos && !t.vel && !t.acc) return ignored("SET_POSITION_TARGET_LOCAL_NED", "position, velocity and acceleration ignored");
  if (PX4) {
    st.sp = t;
    touchStream(now);
    return;
  }
  if (st.mode !== "GUIDED") return ignored("SET_POSITION_TARGET_LOCAL_NED", `not in GUIDED (${st.mode})`);
  touchStream(now);
  st.guided = { sub: "pva", ...t, t: now };
}

function onVision(p, now, msgName) {
  if (!p.every(finite)) return ignored(msgName, "position not finite");
  const was = st.vision !== null && now - st.vision.t <= VISION_TIMEOUT;
  st.vision = { p, t: now };
  if (!was) updateEstimateFlag(now);
}

function updateEstimateFlag(now) {
  const valid = estimate(now) !== null;
  if (valid !== st.estimateValid) {
    st.estimateValid = valid;
    emit({ event: "position_estimate", valid });
  }
}

function ack(command, result, hdr) {
  const a = new common.CommandAck();
  Object.assign(a, { command, result, progress: 0, resultParam2: 0, targetSystem: hdr.sysid, targetComponent: hdr.compid });
  send(a);
}

const CMD = common.MavCmd;
function handleCommand(command, p, hdr, via) {
  const now = nowS();
  let result = 3; // UNSUPPORTED
  switch (command) {
    case CMD.COMPONENT_ARM_DISARM: {
      const action = Math.round(p[0]);
      if (action === 1) result = doArm(p[1]);
      else if (action === 0) result = doDisarm(p[1]);
      else result = PX4 ? 2 : 4;
      break;
    }
    case CMD.DO_SET_MODE: {
      if (!(Math.round(p[0]) & minimal.MavModeFlag.CUSTOM_MODE_ENABLED)) { result = 3; break; }
      const name = PX4 ? modeByPx4(Math.round(p[1]), Math.round(p[2])) : modeByArdu(Math.round(p[1]));
      if (name === null) {
        result = !PX4 && !ARDU_OTHER_MODES.has(Math.round(p[1])) ? 4 : 3;
        emit({ event: "refused", what: "mode", source: via, result: resultName(result), reason: `mode ${p[1]}/${p[2]} not emulated` });
        break;
      }
      result = requestMode(name, "command");
      break;
    }
    case CMD.NAV_LAND:
      result = requestMode(PX4 ? "AUTO.LAND" : "LAND", "command");
      break;
    case CMD.SET_MESSAGE_INTERVAL: {
      const id = Math.round(p[0]);
      const s = streams.get(id);
      if (s) {
        const us = p[1];
        s.interval = us === 0 ? s.defaultInterval : us < 0 ? Infinity : us / 1e6;
        s.next = now;
      }
      emit({ event: "message_interval", msgid: id, interval_us: p[1], emulated: !!s });
      result = 0;
      break;
    }
    case CMD.REQUEST_MESSAGE: {
      const fn = ONE_SHOT.get(Math.round(p[0]));
      result = fn ? 0 : 2;
      if (fn) setImmediate(fn);
      break;
    }
    case CMD.REQUEST_AUTOPILOT_CAPABILITIES:
      result = 0;
      setImmediate(sendAutopilotVersion);
      break;
  }
  const name = CMD[command] ?? null;
  emit({ event: "command", command, name, via, params: p.map((x) => (finite(x) ? round3(x) : x)), result: resultName(result) });
  ack(command, result, hdr);
}

function onSetMode(m) {
  if (!addressed(m.targetSystem, undefined)) return ignored("SET_MODE", "not addressed to us");
  let result;
  let name = null;
  if (!(m.baseMode & minimal.MavModeFlag.CUSTOM_MODE_ENABLED)) result = 3;
  else {
    name = PX4 ? modeByPx4((m.customMode >>> 16) & 0xff, (m.customMode >>> 24) & 0xff) : modeByArdu(m.customMode);
    result = name === null ? (PX4 ? 3 : 4) : requestMode(name, "set_mode");
  }
  // PX4 turns SET_MODE into MAV_CMD_DO_SET_MODE and acks that; ArduPilot acks with the message id.
  const ackCmd = PX4 ? CMD.DO_SET_MODE : 11;
  emit({ event: "command", command: ackCmd, name: "SET_MODE", via: "SET_MODE", params: [m.baseMode, m.customMode], result: resultName(result), mode: name });
  return { ackCmd, result };
}

const rejectCount = { n: 0 };
const signStreams = new Map();
function checkSignature(packet) {
  if (!opt.key) return null;
  if (!packet.signature) return "unsigned";
  if (!packet.signature.matches(opt.key)) return "bad_signature";
  const ts = packet.signature.timestamp;
  const key = `${packet.header.sysid}/${packet.header.compid}/${packet.signature.linkId}`;
  const last = signStreams.get(key);
  if (last !== undefined && ts <= last) return "replayed_timestamp";
  // MAVLink signing: more than a minute behind our own timestamp is rejected.
  const local = Math.max(lastSignTs, Math.floor((Date.now() - MavLinkProtocolV2.SIGNATURE_START_TIME) * 100));
  if (ts + 6_000_000 < local) return "old_timestamp";
  signStreams.set(key, ts);
  return null;
}

function onPacket(packet, rinfo) {
  const now = nowS();
  const hdr = packet.header;
  const bad = checkSignature(packet);
  if (bad) {
    rejectCount.n++;
    emitLimited(`reject:${bad}`, { event: "rejected_unsigned", reason: bad, msgid: hdr.msgid, sysid: hdr.sysid });
    return;
  }
  if (!opt.agentAddr) {
    const key = `${rinfo.address}:${rinfo.port}`;
    if (key !== st.peerKey) {
      st.peerKey = key;
      st.peer = { address: rinfo.address, port: rinfo.port };
      emit({ event: "peer", address: rinfo.address, port: rinfo.port });
    }
  }
  const clazz = REGISTRY[hdr.msgid];
  if (!clazz) return;
  let m;
  try {
    m = packet.protocol.data(packet.payload, clazz);
  } catch (e) {
    emit({ event: "error", what: "decode", msgid: hdr.msgid, message: String(e.message ?? e) });
    return;
  }
  switch (hdr.msgid) {
    case 0: // HEARTBEAT
      if (st.peerHeartbeatLast === null || now - st.peerHeartbeatLast > 3) {
        emit({ event: "peer_heartbeat", sysid: hdr.sysid, compid: hdr.compid, type: m.type, autopilot: m.autopilot });
      }
      st.peerHeartbeatLast = now;
      break;
    case 11: { // SET_MODE
      const r = onSetMode(m);
      if (r) ack(r.ackCmd, r.result, hdr);
      break;
    }
    case 20: { // PARAM_REQUEST_READ
      if (!addressed(m.targetSystem, m.targetComponent)) break;
      const name = m.paramIndex >= 0 ? paramNames[m.paramIndex] : m.paramId;
      if (params[name]) sendParam(name);
      else emit({ event: "param_unknown", param: name ?? m.paramIndex });
      break;
    }
    case 21: // PARAM_REQUEST_LIST
      if (addressed(m.targetSystem, m.targetComponent)) paramNames.forEach((n) => sendParam(n));
      break;
    case 23: { // PARAM_SET
      if (!addressed(m.targetSystem, m.targetComponent)) break;
      const p = params[m.paramId];
      if (!p) {
        emit({ event: "param_unknown", param: m.paramId });
        break;
      }
      if (p.set) p.set(decodeParam(p, m.paramValue));
      emit({ event: "param_set", param: m.paramId, value: p.get(), writable: !!p.set });
      sendParam(m.paramId);
      break;
    }
    case 75: // COMMAND_INT
      if (!addressed(m.targetSystem, m.targetComponent)) return ignored("COMMAND_INT", "not addressed to us");
      handleCommand(m.command, [m._param1, m._param2, m._param3, m._param4, m._param5, m._param6, m._param7], hdr, "COMMAND_INT");
      break;
    case 76: // COMMAND_LONG
      if (!addressed(m.targetSystem, m.targetComponent)) return ignored("COMMAND_LONG", "not addressed to us");
      handleCommand(m.command, [m._param1, m._param2, m._param3, m._param4, m._param5, m._param6, m._param7], hdr, "COMMAND_LONG");
      break;
    case 82: // SET_ATTITUDE_TARGET
      onSetAttitudeTarget(m, now);
      break;
    case 84: // SET_POSITION_TARGET_LOCAL_NED
      onSetPositionTarget(m, now);
      break;
    case 102: // VISION_POSITION_ESTIMATE
      onVision([m.x, m.y, m.z], now, "VISION_POSITION_ESTIMATE");
      break;
    case 331: { // ODOMETRY
      const F = common.MavFrame;
      const ok = [F.LOCAL_NED, F.LOCAL_FRD, F.VISION_NED, F.MOCAP_NED].filter((x) => x !== undefined);
      if (!ok.includes(m.frameId)) return ignored("ODOMETRY", `frame_id ${m.frameId} not emulated`);
      onVision([m.x, m.y, m.z], now, "ODOMETRY");
      break;
    }
    case 111: { // TIMESYNC
      if (m.tc1 === 0n) {
        const r = new common.TimeSync();
        Object.assign(r, { tc1: BigInt(Math.floor(nowS() * 1e9)), ts1: m.ts1, targetSystem: hdr.sysid, targetComponent: hdr.compid });
        send(r);
      }
      break;
    }
  }
}

// ---------------------------------------------------------------- periodic logic
function logic(now) {
  updateEstimateFlag(now);
  const est = st.estimateValid;
  const kind = MODES[st.mode].kind;

  // Set-point stream loss (PX4: COM_OF_LOSS_T, ArduPilot: GUID_TIMEOUT).
  const lossT = PX4 ? opt.ofLossT : opt.guidTimeout;
  if (!st.spLostEmitted && st.spLast !== null && now - st.spLast > lossT) {
    st.spLostEmitted = true;
    let action = "none";
    if (PX4 && st.mode === "OFFBOARD" && st.armed) {
      const to = px4FailsafeMode(px4OblStart(), now);
      action = `failsafe:${to}`;
      emit({ event: "setpoint_stream_lost", mode: st.mode, action, silent_s: round3(now - st.spLast) });
      statusText(2, `Failsafe: no offboard signal, ${PX4_NAMES[to]} mode`);
      enterMode(to, "failsafe");
    } else {
      if (!PX4 && kind === "guided" && st.guided.sub === "angle") action = "level_zero_climb";
      if (!PX4 && kind === "guided" && st.guided.sub !== "angle" && (st.guided.vel || st.guided.acc)) action = "stop";
      emit({ event: "setpoint_stream_lost", mode: st.mode, action, silent_s: round3(now - st.spLast) });
    }
  }

  // Position estimate lost in a mode that needs it.
  if (st.armed && !est) {
    if (PX4) {
      const needs = MODES[st.mode].position || (st.mode === "OFFBOARD" && st.sp && st.sp.kind === "position");
      if (needs) {
        const start = { POSCTL: "ALTCTL", "AUTO.LOITER": "AUTO.LAND" }[st.mode] ?? px4OblStart();
        const to = px4FailsafeMode(start, now);
        if (to !== st.mode) {
          statusText(2, `Failsafe: no local position, ${PX4_NAMES[to]} mode`);
          enterMode(to, "failsafe");
        }
      }
    } else if (MODES[st.mode].position) {
      statusText(2, "EKF Failsafe: changed to LAND Mode");
      enterMode("LAND", "failsafe");
    }
  }

  // Land detector.
  if (!st.grounded) {
    if (st.landed) {
      st.landed = false;
      st.liftoffTime = now;
      if (st.armed) st.tookOff = true;
    }
  } else if (!st.landed && now - st.contactSince >= LAND_DETECT_TIME) {
    st.landed = true;
    st.landedSince = now;
  }
  let ls;
  if (st.landed) ls = 1;
  else if (MODES[st.mode].kind === "land") ls = 4;
  else if (st.liftoffTime !== null && -st.p[2] < 0.5 && now - st.liftoffTime < 5 && st.armed) ls = 3;
  else ls = 2;
  if (ls !== st.landedState) {
    st.landedState = ls;
    emit({ event: "landed_state", state: common.MavLandedState[ls], z: round3(st.p[2]) });
  }
  if (st.liftoffTime !== null && -st.p[2] >= 0.5) st.liftoffTime = null;

  // Auto-disarm.
  if (st.armed && st.landed) {
    const since = now - Math.max(st.landedSince, st.armTime);
    if (PX4) {
      if (st.tookOff && opt.disarmLand >= 0 && since >= opt.disarmLand) disarm("landed", "Disarmed by landing");
      else if (!st.tookOff && opt.disarmPreflight >= 0 && now - st.armTime >= opt.disarmPreflight) disarm("preflight_timeout", "Disarmed by auto preflight disarming");
    } else if (st.mode === "LAND") {
      disarm("land_complete", "Disarming motors");
    } else if (st.mode !== "STABILIZE" && opt.disarmDelay > 0 && since >= opt.disarmDelay) {
      disarm("disarm_delay", "Disarming motors");
    }
  }

  // Link mute ends.
  if (st.muteUntil > 0 && now >= st.muteUntil) {
    st.muteUntil = 0;
    emit({ event: "link_unmuted" });
  }
}

// Each stream keeps its phase: a late tick (a loaded machine) sends what fell due, at most two
// per stream, so the average rate holds; more than one period behind, it starts a new phase.
function telemetry(now) {
  for (const s of streams.values()) {
    if (!Number.isFinite(s.interval)) continue;
    for (let k = 0; k < 2 && now >= s.next; k++) {
      s.fn();
      s.next += s.interval;
    }
    if (s.next < now - s.interval) s.next = now + s.interval;
  }
}

let overruns = 0;
let lastTick = null;
let maxTickGap = 0;
function tick() {
  const now = nowS();
  if (lastTick !== null) maxTickGap = Math.max(maxTickGap, now - lastTick);
  lastTick = now;
  let due = Math.floor(now / DT) - steps;
  if (due > 250) {
    overruns++;
    emit({ event: "overrun", skipped_steps: due - 250, count: overruns });
    steps += due - 250;
    due = 250;
  }
  for (let i = 0; i < due; i++) physicsStep(now);
  logic(now);
  telemetry(now);
}

// ---------------------------------------------------------------- stdin control
function onControl(line) {
  const text = line.trim();
  if (!text) return;
  let c;
  try {
    c = JSON.parse(text);
  } catch {
    emit({ event: "error", what: "stdin line is not JSON", line: text.slice(0, 200) });
    return;
  }
  switch (c.cmd) {
    case "refuse_arm":
      st.refuseArm = typeof c.reason === "string" && c.reason ? c.reason : "Preflight Fail: refused by test";
      emit({ event: "control", cmd: c.cmd, reason: st.refuseArm });
      break;
    case "allow_arm":
      st.refuseArm = null;
      emit({ event: "control", cmd: c.cmd });
      break;
    case "pilot_mode": {
      const name = canonicalMode(c.mode);
      if (!name) {
        emit({ event: "error", what: "pilot_mode: unknown mode", mode: c.mode, modes: Object.keys(MODES) });
        break;
      }
      if (PX4 && !opt.rc) {
        emit({ event: "error", what: "pilot_mode: no RC (--no-rc)" });
        break;
      }
      emit({ event: "control", cmd: c.cmd, mode: name });
      requestMode(name, "pilot");
      break;
    }
    case "mute_heartbeat": {
      const s = Number(c.seconds);
      if (!Number.isFinite(s) || s < 0) {
        emit({ event: "error", what: "mute_heartbeat: bad seconds", seconds: c.seconds });
        break;
      }
      st.muteUntil = nowS() + s;
      emit({ event: "link_muted", seconds: s });
      break;
    }
    case "status":
      emit({ event: "status", mode: st.mode, armed: st.armed, landed: st.landed, landed_state: common.MavLandedState[st.landedState], position: st.p.map(round3), velocity: st.v.map(round3), attitude: Object.fromEntries(Object.entries(qToEuler(st.q)).map(([k, v]) => [k, round3(v)])), thrust: round3(st.thrust), estimate_valid: st.estimateValid, battery_v: round3(st.battery), sent: sentCount, rejected: rejectCount.n, max_tick_gap_ms: Math.round(maxTickGap * 1000) });
      break;
    case "quit":
      quit("stdin quit");
      break;
    default:
      emit({ event: "error", what: "unknown stdin cmd", cmd: c.cmd ?? null });
  }
}

let quitting = false;
function quit(reason) {
  if (quitting) return;
  quitting = true;
  emit({ event: "quit", reason });
  clearInterval(timer);
  try {
    sock.close();
  } catch {
    /* already closed */
  }
  process.exit(0);
}

// ---------------------------------------------------------------- start
// A MAVLink packet never spans UDP datagrams: each datagram is split on its own, so a
// truncated or malformed one cannot swallow the start of the next.
sock.on("message", (buf, rinfo) => {
  const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => crcErrors++ });
  const parser = new MavLinkPacketParser();
  splitter.pipe(parser);
  parser.on("data", (packet) => onPacket(packet, rinfo));
  splitter.end(buf);
});
sock.on("error", (e) => {
  emit({ event: "error", what: "socket", message: String(e.message ?? e) });
  process.exit(1);
});
let timer = null;
sock.bind(opt.listenAddr.port, opt.listenAddr.host, () => {
  // 2 MiB (capped by net.core.rmem_max): on a loaded machine the default ~200 KiB fills while
  // the process waits for a CPU, and the kernel drops datagrams.
  try {
    sock.setRecvBufferSize(2 * 1024 * 1024);
  } catch {
    /* keep the default */
  }
  emit({ event: "ready", port: sock.address().port, autopilot: opt.autopilot, system_id: SYSID, signing: !!opt.key });
  timer = setInterval(tick, 4);
  // stdin only after "ready", so that the ready line is always the first one.
  const rl = readline.createInterface({ input: process.stdin });
  rl.on("line", onControl);
  rl.on("close", () => quit("stdin closed"));
});
process.on("SIGTERM", () => quit("SIGTERM"));
process.on("SIGINT", () => quit("SIGINT"));
