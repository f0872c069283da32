#pragma once
// The MAVLink enumeration values a companion computer uses, named as in common.xml /
// minimal.xml and typed like the message fields that carry them (so no casts are needed).
// The conformance check (tests/mavlink/test_conformance.cpp) compares each with node-mavlink.
#include <cstdint>

namespace pingpose::mavlink {

// MAV_CMD (COMMAND_LONG.command, COMMAND_ACK.command)
inline constexpr std::uint16_t MAV_CMD_NAV_LAND = 21;
inline constexpr std::uint16_t MAV_CMD_NAV_TAKEOFF = 22;
inline constexpr std::uint16_t MAV_CMD_DO_SET_MODE = 176;
inline constexpr std::uint16_t MAV_CMD_COMPONENT_ARM_DISARM = 400;
inline constexpr std::uint16_t MAV_CMD_SET_MESSAGE_INTERVAL = 511;
inline constexpr std::uint16_t MAV_CMD_REQUEST_MESSAGE = 512;

// MAV_RESULT (COMMAND_ACK.result)
inline constexpr std::uint8_t MAV_RESULT_ACCEPTED = 0;
inline constexpr std::uint8_t MAV_RESULT_TEMPORARILY_REJECTED = 1;
inline constexpr std::uint8_t MAV_RESULT_DENIED = 2;
inline constexpr std::uint8_t MAV_RESULT_UNSUPPORTED = 3;
inline constexpr std::uint8_t MAV_RESULT_FAILED = 4;
inline constexpr std::uint8_t MAV_RESULT_IN_PROGRESS = 5;
inline constexpr std::uint8_t MAV_RESULT_CANCELLED = 6;
inline constexpr std::uint8_t MAV_RESULT_COMMAND_LONG_ONLY = 7;
inline constexpr std::uint8_t MAV_RESULT_COMMAND_INT_ONLY = 8;
inline constexpr std::uint8_t MAV_RESULT_COMMAND_UNSUPPORTED_MAV_FRAME = 9;

// MAV_MODE_FLAG (HEARTBEAT.base_mode bits)
inline constexpr std::uint8_t MAV_MODE_FLAG_CUSTOM_MODE_ENABLED = 1;
inline constexpr std::uint8_t MAV_MODE_FLAG_TEST_ENABLED = 2;
inline constexpr std::uint8_t MAV_MODE_FLAG_AUTO_ENABLED = 4;
inline constexpr std::uint8_t MAV_MODE_FLAG_GUIDED_ENABLED = 8;
inline constexpr std::uint8_t MAV_MODE_FLAG_STABILIZE_ENABLED = 16;
inline constexpr std::uint8_t MAV_MODE_FLAG_HIL_ENABLED = 32;
inline constexpr std::uint8_t MAV_MODE_FLAG_MANUAL_INPUT_ENABLED = 64;
inline constexpr std::uint8_t MAV_MODE_FLAG_SAFETY_ARMED = 128;

// MAV_AUTOPILOT (HEARTBEAT.autopilot)
inline constexpr std::uint8_t MAV_AUTOPILOT_GENERIC = 0;
inline constexpr std::uint8_t MAV_AUTOPILOT_ARDUPILOTMEGA = 3;
inline constexpr std::uint8_t MAV_AUTOPILOT_INVALID = 8;  // not a flight controller
inline constexpr std::uint8_t MAV_AUTOPILOT_PX4 = 12;

// MAV_TYPE (HEARTBEAT.type)
inline constexpr std::uint8_t MAV_TYPE_GENERIC = 0;
inline constexpr std::uint8_t MAV_TYPE_FIXED_WING = 1;
inline constexpr std::uint8_t MAV_TYPE_QUADROTOR = 2;
inline constexpr std::uint8_t MAV_TYPE_COAXIAL = 3;
inline constexpr std::uint8_t MAV_TYPE_HELICOPTER = 4;
inline constexpr std::uint8_t MAV_TYPE_GCS = 6;
inline constexpr std::uint8_t MAV_TYPE_HEXAROTOR = 13;
inline constexpr std::uint8_t MAV_TYPE_OCTOROTOR = 14;
inline constexpr std::uint8_t MAV_TYPE_TRICOPTER = 15;
inline constexpr std::uint8_t MAV_TYPE_ONBOARD_CONTROLLER = 18;
inline constexpr std::uint8_t MAV_TYPE_GIMBAL = 26;
inline constexpr std::uint8_t MAV_TYPE_DODECAROTOR = 29;
inline constexpr std::uint8_t MAV_TYPE_CAMERA = 30;
inline constexpr std::uint8_t MAV_TYPE_DECAROTOR = 35;

// MAV_STATE (HEARTBEAT.system_status)
inline constexpr std::uint8_t MAV_STATE_UNINIT = 0;
inline constexpr std::uint8_t MAV_STATE_BOOT = 1;
inline constexpr std::uint8_t MAV_STATE_CALIBRATING = 2;
inline constexpr std::uint8_t MAV_STATE_STANDBY = 3;
inline constexpr std::uint8_t MAV_STATE_ACTIVE = 4;
inline constexpr std::uint8_t MAV_STATE_CRITICAL = 5;
inline constexpr std::uint8_t MAV_STATE_EMERGENCY = 6;
inline constexpr std::uint8_t MAV_STATE_POWEROFF = 7;
inline constexpr std::uint8_t MAV_STATE_FLIGHT_TERMINATION = 8;

// MAV_LANDED_STATE (EXTENDED_SYS_STATE.landed_state)
inline constexpr std::uint8_t MAV_LANDED_STATE_UNDEFINED = 0;
inline constexpr std::uint8_t MAV_LANDED_STATE_ON_GROUND = 1;
inline constexpr std::uint8_t MAV_LANDED_STATE_IN_AIR = 2;
inline constexpr std::uint8_t MAV_LANDED_STATE_TAKEOFF = 3;
inline constexpr std::uint8_t MAV_LANDED_STATE_LANDING = 4;

// MAV_VTOL_STATE (EXTENDED_SYS_STATE.vtol_state)
inline constexpr std::uint8_t MAV_VTOL_STATE_UNDEFINED = 0;
inline constexpr std::uint8_t MAV_VTOL_STATE_TRANSITION_TO_FW = 1;
inline constexpr std::uint8_t MAV_VTOL_STATE_TRANSITION_TO_MC = 2;
inline constexpr std::uint8_t MAV_VTOL_STATE_MC = 3;
inline constexpr std::uint8_t MAV_VTOL_STATE_FW = 4;

// MAV_FRAME (coordinate_frame, ODOMETRY.frame_id / child_frame_id)
inline constexpr std::uint8_t MAV_FRAME_LOCAL_NED = 1;
inline constexpr std::uint8_t MAV_FRAME_LOCAL_OFFSET_NED = 7;
inline constexpr std::uint8_t MAV_FRAME_BODY_NED = 8;
inline constexpr std::uint8_t MAV_FRAME_BODY_OFFSET_NED = 9;
inline constexpr std::uint8_t MAV_FRAME_BODY_FRD = 12;
inline constexpr std::uint8_t MAV_FRAME_LOCAL_FRD = 20;
inline constexpr std::uint8_t MAV_FRAME_LOCAL_FLU = 21;

// MAV_ESTIMATOR_TYPE (ODOMETRY.estimator_type)
inline constexpr std::uint8_t MAV_ESTIMATOR_TYPE_UNKNOWN = 0;
inline constexpr std::uint8_t MAV_ESTIMATOR_TYPE_NAIVE = 1;
inline constexpr std::uint8_t MAV_ESTIMATOR_TYPE_VISION = 2;
inline constexpr std::uint8_t MAV_ESTIMATOR_TYPE_VIO = 3;
inline constexpr std::uint8_t MAV_ESTIMATOR_TYPE_GPS = 4;
inline constexpr std::uint8_t MAV_ESTIMATOR_TYPE_GPS_INS = 5;
inline constexpr std::uint8_t MAV_ESTIMATOR_TYPE_MOCAP = 6;
inline constexpr std::uint8_t MAV_ESTIMATOR_TYPE_LIDAR = 7;
inline constexpr std::uint8_t MAV_ESTIMATOR_TYPE_AUTOPILOT = 8;

// MAV_COMPONENT (component ids)
inline constexpr std::uint8_t MAV_COMP_ID_ALL = 0;
inline constexpr std::uint8_t MAV_COMP_ID_AUTOPILOT1 = 1;
inline constexpr std::uint8_t MAV_COMP_ID_MISSIONPLANNER = 190;
inline constexpr std::uint8_t MAV_COMP_ID_ONBOARD_COMPUTER = 191;
inline constexpr std::uint8_t MAV_COMP_ID_PATHPLANNER = 195;
inline constexpr std::uint8_t MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY = 197;

// MAV_SEVERITY (STATUSTEXT.severity)
inline constexpr std::uint8_t MAV_SEVERITY_EMERGENCY = 0;
inline constexpr std::uint8_t MAV_SEVERITY_ALERT = 1;
inline constexpr std::uint8_t MAV_SEVERITY_CRITICAL = 2;
inline constexpr std::uint8_t MAV_SEVERITY_ERROR = 3;
inline constexpr std::uint8_t MAV_SEVERITY_WARNING = 4;
inline constexpr std::uint8_t MAV_SEVERITY_NOTICE = 5;
inline constexpr std::uint8_t MAV_SEVERITY_INFO = 6;
inline constexpr std::uint8_t MAV_SEVERITY_DEBUG = 7;

// ATTITUDE_TARGET_TYPEMASK (SET_ATTITUDE_TARGET / ATTITUDE_TARGET.type_mask bits)
inline constexpr std::uint8_t ATTITUDE_TARGET_TYPEMASK_BODY_ROLL_RATE_IGNORE = 1;
inline constexpr std::uint8_t ATTITUDE_TARGET_TYPEMASK_BODY_PITCH_RATE_IGNORE = 2;
inline constexpr std::uint8_t ATTITUDE_TARGET_TYPEMASK_BODY_YAW_RATE_IGNORE = 4;
inline constexpr std::uint8_t ATTITUDE_TARGET_TYPEMASK_THRUST_BODY_SET = 32;
inline constexpr std::uint8_t ATTITUDE_TARGET_TYPEMASK_THROTTLE_IGNORE = 64;
inline constexpr std::uint8_t ATTITUDE_TARGET_TYPEMASK_ATTITUDE_IGNORE = 128;

// POSITION_TARGET_TYPEMASK (SET_POSITION_TARGET_LOCAL_NED / POSITION_TARGET_LOCAL_NED bits)
inline constexpr std::uint16_t POSITION_TARGET_TYPEMASK_X_IGNORE = 1;
inline constexpr std::uint16_t POSITION_TARGET_TYPEMASK_Y_IGNORE = 2;
inline constexpr std::uint16_t POSITION_TARGET_TYPEMASK_Z_IGNORE = 4;
inline constexpr std::uint16_t POSITION_TARGET_TYPEMASK_VX_IGNORE = 8;
inline constexpr std::uint16_t POSITION_TARGET_TYPEMASK_VY_IGNORE = 16;
inline constexpr std::uint16_t POSITION_TARGET_TYPEMASK_VZ_IGNORE = 32;
inline constexpr std::uint16_t POSITION_TARGET_TYPEMASK_AX_IGNORE = 64;
inline constexpr std::uint16_t POSITION_TARGET_TYPEMASK_AY_IGNORE = 128;
inline constexpr std::uint16_t POSITION_TARGET_TYPEMASK_AZ_IGNORE = 256;
inline constexpr std::uint16_t POSITION_TARGET_TYPEMASK_FORCE_SET = 512;
inline constexpr std::uint16_t POSITION_TARGET_TYPEMASK_YAW_IGNORE = 1024;
inline constexpr std::uint16_t POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE = 2048;

}  // namespace pingpose::mavlink
