/*
 * ccpp_follower: drive a complete-coverage path planned by ccpp-tui, one grid cell at a time,
 * and report every cell over USB serial so `ccpp-tui MAP --port ...` colours the coverage live.
 *
 * The path comes from path.h, written by `ccpp-tui firmware MAP OUTDIR` (or `ccpp-tui plan MAP
 * --arduino-header path.h`).  Board: Arduino Mega 2560.  Serial: 115200 baud, lines end in \r\n.
 *
 * Robot to host:  READY          at boot (also after every reset: opening the port resets the board)
 *                 POS,x,y        on the start cell, then after each cell driven (y up from the bottom)
 *                 OBS,x,y        the bumper fired on the way into cell (x, y); the robot stops there
 *                 DONE           the path is finished
 *                 anything else  free text (PAUSED, RESUMED, STOPPED, ...)
 * Host to robot:  PAUSE, RESUME, STOP (one per line, any case).  They take effect when the current
 *                 cell is done, so a POS line always tells where the robot really is.  STOP is final;
 *                 reset the board to start the path again.
 *
 * The motor hooks (setupMotors(), turnTo(), driveOneCell()) and the bump switch are in
 * motor_hooks.h beside this sketch, which ccpp_stream.ino shares: fill the hooks in to drive a
 * real robot.  As shipped they only wait, so the sketch runs on a bare board or in simavr.
 * serial_lines.h, shared the same way, reads the host's lines.
 */

#include <avr/pgmspace.h>
#include <avr/sleep.h>

#include "path.h"

/* ---- Settings: edit here, or pass -D at build time (make CCPP_FLAGS='-DCCPP_DRIVE_MS=0') ---- */

#ifndef CCPP_BAUD
#define CCPP_BAUD 115200UL
#endif
/* Time between READY and the first move: put the robot down, let the host connect. */
#ifndef CCPP_START_DELAY_MS
#define CCPP_START_DELAY_MS 3000UL
#endif
/* Start part-way along the path, at this step (put the robot on that cell, facing
   CCPP_START_HEADING), to finish a run that was cut short. */
#ifndef CCPP_FIRST_STEP
#define CCPP_FIRST_STEP 0
#endif
#if CCPP_FIRST_STEP >= CCPP_STEPS
#error "CCPP_FIRST_STEP must be a step of the path: below CCPP_STEPS in path.h"
#endif
/* Defined: after DONE, OBS or STOP, halt the CPU (sleep with interrupts off) instead of idling.
   simavr ends the emulation when the CPU halts, which is how the tests run it. */
/* #define CCPP_HALT_WHEN_FINISHED */

/* The motor hooks, the bump switch, their settings (CCPP_DRIVE_MS, CCPP_TURN_MS, CCPP_BUMP_PIN,
   CCPP_START_HEADING) and the Heading and Cell types. */
#include "motor_hooks.h"

/* The host's lines: serviceSerial() hands each to lineFromHost() below.  Commands are short; a
   longer line is answered "unknown command". */
#define CCPP_LINE_CHARS 11
#include "serial_lines.h"

/* ---- The path in flash ---- */

/* Path step `step` (0 is the start).  The path may exceed 64 KiB of flash, so it is read
   through far addresses. */
static Cell pathCell(uint32_t step) {
  uint_farptr_t address = ccppChunkAddress(step / CCPP_CHUNK_STEPS) +
                          (step % CCPP_CHUNK_STEPS) * 2 * CCPP_COORD_BYTES;
  Cell cell;
#if CCPP_COORD_BYTES == 1
  cell.x = pgm_read_byte_far(address);
  cell.y = pgm_read_byte_far(address + 1);
#else
  cell.x = pgm_read_word_far(address);
  cell.y = pgm_read_word_far(address + 2);
#endif
  return cell;
}

/* The heading that takes `from` to its 4-neighbour `to` (the planner only makes such moves). */
static Heading headingBetween(Cell from, Cell to) {
  if (to.y > from.y) return NORTH;
  if (to.y < from.y) return SOUTH;
  return to.x > from.x ? EAST : WEST;
}

/* ---- Run state ---- */

enum RunState : uint8_t { RUNNING, PAUSED, FINISHED };

static RunState runState = RUNNING;
/* Host commands, acted on at the next cell boundary. */
static bool pauseRequested = false;
static bool stopRequested = false;
static uint32_t nextStep = CCPP_FIRST_STEP + 1;
static Cell position;

static void printCellMessage(const __FlashStringHelper *keyword, Cell cell) {
  Serial.print(keyword);
  Serial.print(cell.x);
  Serial.print(',');
  Serial.println(cell.y);
}

static void finish(const __FlashStringHelper *message) {
  Serial.println(message);
  runState = FINISHED;
#ifdef CCPP_HALT_WHEN_FINISHED
  Serial.flush();
  cli();
  sleep_enable();
  sleep_cpu();
#endif
}

/* ---- Host commands ---- */

/* A line from the host (serviceSerial() in serial_lines.h hands it over): PAUSE, RESUME, STOP. */
static void lineFromHost(char *line, uint8_t, bool tooLong) {
  char *text = trimSpaces(line);
  if (*text == '\0') return;
  if (tooLong) {
    Serial.println(F("unknown command"));
  } else if (strcasecmp_P(text, PSTR("PAUSE")) == 0) {
    pauseRequested = true;
  } else if (strcasecmp_P(text, PSTR("RESUME")) == 0) {
    pauseRequested = false;
    if (runState == PAUSED) {
      runState = RUNNING;
      Serial.println(F("RESUMED"));
    }
  } else if (strcasecmp_P(text, PSTR("STOP")) == 0) {
    stopRequested = true;
  } else {
    Serial.print(F("unknown command: "));
    Serial.println(text);
  }
}

/* ---- Arduino entry points ---- */

void setup() {
  Serial.begin(CCPP_BAUD);
  setupHardware();
  Serial.println(F("READY"));
  Serial.print(F("ccpp_follower: "));
  Serial.print(CCPP_STEPS);
  Serial.print(F(" steps on a "));
  Serial.print(CCPP_MAP_WIDTH);
  Serial.print('x');
  Serial.print(CCPP_MAP_HEIGHT);
  Serial.print(F(" map, facing "));
  Serial.println(HEADING_NAMES[heading]);
  position = pathCell(CCPP_FIRST_STEP);
  printCellMessage(F("POS,"), position);
  unsigned long began = millis();
  while (millis() - began < CCPP_START_DELAY_MS && !stopRequested) serviceSerial();
}

void loop() {
  serviceSerial();
  if (runState == FINISHED) return;
  if (stopRequested) {
    finish(F("STOPPED"));
    return;
  }
  if (pauseRequested && runState == RUNNING) {
    runState = PAUSED;
    Serial.println(F("PAUSED"));
  }
  if (runState == PAUSED) return;
  if (nextStep >= CCPP_STEPS) {
    finish(F("DONE"));
    return;
  }
  Cell target = pathCell(nextStep);
  Heading wanted = headingBetween(position, target);
  if (wanted != heading) {
    turnTo(wanted);
    heading = wanted;
  }
  if (bumpPressed() || !driveOneCell()) {
    printCellMessage(F("OBS,"), target);
    finish(F("STOPPED"));
    return;
  }
  position = target;
  nextStep++;
  printCellMessage(F("POS,"), position);
}
