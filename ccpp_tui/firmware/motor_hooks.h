/*
 * motor_hooks.h: the motor hooks, the bump switch and the grid types that both ccpp-tui sketches
 * (ccpp_follower.ino and ccpp_stream.ino) use.  `ccpp-tui firmware` writes it into the sketch
 * folder beside the sketch; like the sketch it is yours to edit, and an edited copy is kept.
 *
 * To drive a real robot, fill in the three MOTOR HOOKS below: setupMotors(), turnTo() and
 * driveOneCell().  As shipped they only wait, so the sketch runs on a bare board or in simavr.
 *
 * The sketch includes this after its own settings, and serial_lines.h (the other header both
 * sketches share) beside it: its serviceSerial() reads the host's lines while the hooks wait.
 */
#ifndef CCPP_MOTOR_HOOKS_H
#define CCPP_MOTOR_HOOKS_H

#include <Arduino.h>

/* ---- Settings: edit here, or pass -D at build time (make CCPP_FLAGS='-DCCPP_DRIVE_MS=0') ---- */

/* How long the default hooks take for one cell and for a 90 degree turn.  path.h (the follower)
   and robot.h (the streaming sketch) set them from the planner's robot model (cell size / speed,
   turn time); these are fallbacks. */
#ifndef CCPP_DRIVE_MS
#define CCPP_DRIVE_MS 1250UL
#endif
#ifndef CCPP_TURN_MS
#define CCPP_TURN_MS 1000UL
#endif
/* Bump sensor: a switch from this pin to GND, read with the internal pull-up, so LOW means
   pressed.  -1: no bump sensor. */
#ifndef CCPP_BUMP_PIN
#define CCPP_BUMP_PIN -1
#endif
/* The way the robot faces on the start cell (or when it is put down): 0 north (+y), 1 east (+x),
   2 south, 3 west. */
#ifndef CCPP_START_HEADING
#define CCPP_START_HEADING 0
#endif

/* ---- Headings and cells ---- */

enum Heading : uint8_t { NORTH = 0, EAST = 1, SOUTH = 2, WEST = 3 };

static const char HEADING_NAMES[] = "NESW";

struct Cell {
  uint16_t x;
  uint16_t y;
};

/* The way the robot faces now; the sketch sets it after each turnTo(). */
static Heading heading = (Heading)CCPP_START_HEADING;

/* ---- The bump switch ---- */

/* True while the bump sensor is pressed. */
bool bumpPressed() {
#if CCPP_BUMP_PIN >= 0
  return digitalRead(CCPP_BUMP_PIN) == LOW;
#else
  return false;
#endif
}

/* serial_lines.h's: reads the host's lines and hands them to the sketch. */
static void serviceSerial();

/* Wait `ms` milliseconds while reading the host's lines; false as soon as the bumper fires. */
bool waitWatchingBumper(unsigned long ms) {
  unsigned long began = millis();
  do {
    serviceSerial();
    if (bumpPressed()) return false;
  } while (millis() - began < ms);
  return true;
}

/* ==== MOTOR HOOKS: put the robot's motor code here ========================================= */

/* Called once at boot: set the motor driver pins up. */
void setupMotors() {
}

/* Turn on the spot from `heading` (the current one) to `target`.  quarterTurns is 1 for 90
   degrees clockwise, 3 for 90 degrees anticlockwise, 2 for a half turn. */
void turnTo(Heading target) {
  uint8_t quarterTurns = (uint8_t)(target - heading + 4) % 4;
  unsigned long ms = (quarterTurns == 2 ? 2 : 1) * CCPP_TURN_MS;
  waitWatchingBumper(ms);  // a real robot: spin the wheels in opposite directions for `ms`
}

/* Drive forward one cell.  Return false if the bumper fired on the way (then back up to the cell
   you came from): the sketch reports the cell ahead as an obstacle (OBS); the follower stops
   there, the streaming sketch waits for a new route. */
bool driveOneCell() {
  return waitWatchingBumper(CCPP_DRIVE_MS);  // a real robot: drive both wheels, count encoder ticks
}

/* ==== end of the motor hooks ================================================================ */

/* At boot: the bump switch's pull-up, then setupMotors(). */
static void setupHardware() {
#if CCPP_BUMP_PIN >= 0
  pinMode(CCPP_BUMP_PIN, INPUT_PULLUP);
#endif
  setupMotors();
}

#endif /* CCPP_MOTOR_HOOKS_H */
