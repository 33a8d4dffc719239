/*
 * ccpp_stream: drive a complete-coverage path that the host streams over USB serial, a window of
 * moves at a time (protocol version 2), so `ccpp-tui monitor MAP --port ...` can replan around
 * an obstacle the map lacks and the robot drives on without a rebuild.  The sketch holds no path:
 * it works for any map whose cells fit the link's numbers.  Written by `ccpp-tui firmware MAP
 * OUTDIR --stream`.  Board: Arduino Mega 2560.  Serial: 115200 baud, lines end in \r\n.
 *
 * Every line, both ways, is $BODY*HH: HH is the CRC-8 of BODY (polynomial 0x07, initial 0) in
 * upper-case hex.  A host line whose check fails is ignored; the host sends it again.
 *
 * Robot to host (seq counts the robot's lines from 0 at boot; step counts the moves driven):
 *   READY,seq,2,capacity            booted; speaks version 2; holds up to `capacity` moves
 *   HERE,seq,capacity[,route,step,x,y,heading]
 *                                   where it is (after boot, when asked, and every second after a
 *                                   hand move until a new route comes); no cell: it does not know
 *                                   (a power-on), and waits for AT
 *   ACK,seq,hseq,route,step,end     took host line hseq; holds the moves of `route` up to step `end`
 *   POS,seq,step,x,y                drove move `step`, now on (x, y)
 *   OBS,seq,step,x,y                the bumper fired on the way into (x, y): stays on its cell,
 *                                   drops its moves and waits for a new route (said every second)
 *   WAIT,seq,route,step             no moves in hand: stopped, waiting (said every second)
 *   DONE,seq,step                   drove the route's last move (said every second until the
 *                                   host's DONE)
 *   PAUSED,seq  RESUMED,seq  STOPPED,seq
 * Host to robot (hseq counts the host's lines):
 *   WHERE,hseq                      say HERE
 *   AT,hseq,step,x,y,heading        you are on (x, y) after `step` moves (heading NESW, - to keep)
 *   MOVES,hseq,route,start,last,NNEESW...
 *                                   the moves of `route` after step `start`, one heading a move;
 *                                   last=1: the route ends with them.  A new route replaces what
 *                                   is left of the old one and must start at the robot's step.
 *   PAUSE,hseq  RESUME,hseq  STOP,hseq  DONE,hseq
 * PAUSE, RESUME and STOP also work unchecked, typed in a serial monitor.  They take effect when the
 * current cell is done, so a POS line always tells where the robot really is.
 *
 * The robot keeps its cell, heading and step in RAM that a reset does not clear (.noinit, checked
 * with a CRC), so after a reset (the reset button, or the host opening the port) it says HERE with
 * them and the run goes on; after a power-on it does not know, and the host tells it with AT.
 *
 * The motor hooks (setupMotors(), turnTo(), driveOneCell()) and the bump switch are in
 * motor_hooks.h beside this sketch, which ccpp_follower.ino shares: fill the hooks in to drive a
 * real robot.  As shipped they only wait, so the sketch runs on a bare board or in simavr.
 * serial_lines.h, shared the same way, reads the host's lines.  A fourth hook, movedByHand()
 * below, lets a robot that knows when it was carried to another cell (a button, a position fix)
 * say so; the host then replans from there.
 */

#include <avr/sleep.h>

/* robot.h, written beside this sketch by `ccpp-tui firmware --stream`, sets the hooks' timings
   from the robot model; without it the defaults in motor_hooks.h apply. */
#if defined(__has_include)
#if __has_include("robot.h")
#include "robot.h"
#endif
#endif

/* ---- Settings: edit here, or pass -D at build time (make CCPP_FLAGS='-DCCPP_DRIVE_MS=0') ---- */

#ifndef CCPP_BAUD
#define CCPP_BAUD 115200UL
#endif
/* Moves held at once (one byte each).  The host sends more as these are driven. */
#ifndef CCPP_CAPACITY
#define CCPP_CAPACITY 256
#endif
/* How often the robot repeats WAIT, OBS, DONE or HERE while it waits. */
#ifndef CCPP_HEARTBEAT_MS
#define CCPP_HEARTBEAT_MS 1000UL
#endif
/* Defined: after DONE (answered) or STOP, halt the CPU (sleep with interrupts off) instead of
   idling.  simavr ends the emulation when the CPU halts, which is how the tests run it. */
/* #define CCPP_HALT_WHEN_FINISHED */

#if CCPP_CAPACITY < 1 || CCPP_CAPACITY > 4096
#error "CCPP_CAPACITY must be from 1 to 4096 moves"
#endif

/* The motor hooks, the bump switch, their settings (CCPP_DRIVE_MS, CCPP_TURN_MS, CCPP_BUMP_PIN,
   CCPP_START_HEADING) and the Heading and Cell types. */
#include "motor_hooks.h"

/* The host's lines: serviceSerial() hands each to lineFromHost() below.  The longest is a window
   of MOVES; a longer line is dropped. */
#define CCPP_LINE_CHARS 79
#include "serial_lines.h"

static const uint8_t PROTOCOL_VERSION = 2;

/* ---- What survives a reset ---- */

struct Kept {
  uint32_t magic;
  uint32_t step;
  Cell cell;
  uint8_t heading;
  uint8_t check;
};
static const uint32_t KEPT_MAGIC = 0x43435032UL; /* "CCP2" */
static Kept kept __attribute__((section(".noinit")));

static uint8_t crc8(const uint8_t *data, uint16_t length, uint8_t crc = 0) {
  while (length--) {
    crc ^= *data++;
    for (uint8_t bit = 0; bit < 8; bit++) crc = (crc & 0x80) ? (uint8_t)((crc << 1) ^ 0x07) : (uint8_t)(crc << 1);
  }
  return crc;
}

static uint8_t keptCheck() { return crc8((const uint8_t *)&kept, sizeof kept - 1); }

/* ---- Run state ---- */

static bool located = false;
static Cell position;
static uint32_t step = 0;
static uint16_t route = 0;
static uint8_t moves[CCPP_CAPACITY];
static uint16_t movesHead = 0;  /* index of the next move to drive */
static uint16_t movesCount = 0; /* moves in hand: they take the robot to step + movesCount */
static bool routeEnds = false;  /* the last window of the route is in hand */
static bool blocked = false;    /* OBS said: waiting for a new route */
static Cell obstacle;
static bool doneSaid = false;
static bool carried = false; /* moved by hand: saying HERE until a new route comes */
static uint32_t lastControl = 0; /* the newest host command line seen */
static uint32_t seq = 0;
static bool pauseRequested = false;
static bool stopRequested = false;
static bool paused = false;
static bool finished = false;
static unsigned long lastHeartbeat = 0;

/* Drop the moves in hand and the OBS or DONE said of them: for a new route, or on a new cell. */
static void dropMoves() {
  movesCount = 0;
  routeEnds = false;
  blocked = false;
  doneSaid = false;
}

static void keep() {
  kept.magic = KEPT_MAGIC;
  kept.step = step;
  kept.cell = position;
  kept.heading = heading;
  kept.check = keptCheck();
}

/* ---- Checked lines out ---- */

static char outLine[72];
static uint8_t outLength;

static void begin(const __FlashStringHelper *kind) {
  strncpy_P(outLine, (const char *)kind, sizeof outLine - 1);
  outLength = strlen(outLine);
}

static void add(uint32_t number) {
  char digits[11];
  ultoa(number, digits, 10);
  outLine[outLength++] = ',';
  for (char *d = digits; *d && outLength < sizeof outLine - 5; d++) outLine[outLength++] = *d;
}

static void addChar(char c) {
  outLine[outLength++] = ',';
  outLine[outLength++] = c;
}

static void beginLine(const __FlashStringHelper *kind) {
  begin(kind);
  add(seq++);
}

static void send() {
  static const char HEX_DIGITS[] = "0123456789ABCDEF";
  uint8_t crc = crc8((const uint8_t *)outLine, outLength);
  Serial.write('$');
  Serial.write((const uint8_t *)outLine, outLength);
  Serial.write('*');
  Serial.write(HEX_DIGITS[crc >> 4]);
  Serial.write(HEX_DIGITS[crc & 0x0F]);
  Serial.write("\r\n");
}

static void sayCell(const __FlashStringHelper *kind, Cell cell) {
  beginLine(kind);
  add(step);
  add(cell.x);
  add(cell.y);
  send();
}

static void sayHere() {
  beginLine(F("HERE"));
  add(CCPP_CAPACITY);
  if (located) {
    add(route);
    add(step);
    add(position.x);
    add(position.y);
    addChar(HEADING_NAMES[heading]);
  }
  send();
}

static void sayAck(uint32_t hseq) {
  beginLine(F("ACK"));
  add(hseq);
  add(route);
  add(step);
  add(step + movesCount);
  send();
}

static void say(const __FlashStringHelper *kind) {
  beginLine(kind);
  send();
}

static void finish() {
  finished = true;
#ifdef CCPP_HALT_WHEN_FINISHED
  Serial.flush();
  cli();
  sleep_enable();
  sleep_cpu();
#endif
}

/* ==== The fourth hook (the motor hooks are in motor_hooks.h) ================================ */

/* Return true, with `where` set, when the robot has been put down on another cell by hand (say a
   "here" button pressed with the cell from a position fix).  The sketch drops its moves, says
   HERE and waits for the host's new route.  As shipped: never. */
bool movedByHand(Cell &where) {
  (void)where;
  return false;
}

/* ==== end of the fourth hook =============================================================== */

/* ---- Checked lines in ---- */

static int8_t hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/* The next comma-separated field of `*text` (cut there), or NULL when there is none. */
static char *nextField(char **text) {
  if (*text == NULL) return NULL;
  char *field = *text;
  char *comma = strchr(field, ',');
  if (comma) {
    *comma = '\0';
    *text = comma + 1;
  } else {
    *text = NULL;
  }
  return field;
}

/* A field of 1 to 10 digits as a number; false if it is not one. */
static bool number(const char *field, uint32_t *value) {
  if (field == NULL || *field == '\0' || strlen(field) > 10) return false;
  uint32_t result = 0;
  for (const char *c = field; *c; c++) {
    if (*c < '0' || *c > '9') return false;
    result = result * 10 + (uint32_t)(*c - '0');
  }
  *value = result;
  return true;
}

static int8_t headingOf(char letter) {
  const char *found = strchr(HEADING_NAMES, letter);
  return (letter != '\0' && found) ? (int8_t)(found - HEADING_NAMES) : -1;
}

static void command(const char *name) {
  if (strcasecmp_P(name, PSTR("PAUSE")) == 0) {
    pauseRequested = true;
  } else if (strcasecmp_P(name, PSTR("RESUME")) == 0) {
    pauseRequested = false;
    if (paused) {
      paused = false;
      say(F("RESUMED"));
    }
  } else if (strcasecmp_P(name, PSTR("STOP")) == 0) {
    stopRequested = true;
  }
}

static void takeMoves(uint32_t newRoute, uint32_t start, bool last, const char *letters) {
  for (const char *c = letters; *c; c++) {
    if (headingOf(*c) < 0) return;
  }
  if (!located) return;
  if (newRoute == route && carried) return; /* the old route's moves, from another cell */
  if (newRoute != route) {
    if (start != step) return; /* a new route starts where the robot is */
    route = (uint16_t)newRoute;
    carried = false;
    dropMoves();
  }
  uint32_t end = step + movesCount;
  if (start > end) return; /* a window before this one was lost: the host sends it again */
  uint16_t length = strlen(letters);
  uint32_t skip = end - start;
  for (uint32_t i = skip; i < length && movesCount < CCPP_CAPACITY; i++) {
    moves[(movesHead + movesCount) % CCPP_CAPACITY] = (uint8_t)headingOf(letters[i]);
    movesCount++;
  }
  if (last && start + length == step + movesCount) routeEnds = true;
}

static void hostLine(char *body) {
  char *rest = body;
  char *kind = nextField(&rest);
  uint32_t hseq;
  if (!number(nextField(&rest), &hseq)) return;
  if (strcmp_P(kind, PSTR("WHERE")) == 0) {
    lastControl = hseq; /* a host that starts over numbers its lines anew */
    sayHere();
    return;
  }
  if (strcmp_P(kind, PSTR("DONE")) == 0) {
    if (doneSaid) finish();
    return;
  }
  if (strcmp_P(kind, PSTR("MOVES")) == 0) {
    uint32_t newRoute, start, last;
    if (!number(nextField(&rest), &newRoute) || !number(nextField(&rest), &start) ||
        !number(nextField(&rest), &last))
      return;
    char *letters = nextField(&rest);
    if (letters == NULL || rest != NULL) return;
    takeMoves(newRoute, start, last == 1, letters);
    sayAck(hseq);
    return;
  }
  if (hseq <= lastControl) {
    sayAck(hseq); /* a line seen before: acknowledged, ignored */
    return;
  }
  if (strcmp_P(kind, PSTR("AT")) == 0) {
    uint32_t newStep, x, y;
    if (!number(nextField(&rest), &newStep) || !number(nextField(&rest), &x) ||
        !number(nextField(&rest), &y) || x > 65535 || y > 65535)
      return;
    char *headingField = nextField(&rest);
    if (headingField == NULL || strlen(headingField) != 1) return;
    int8_t newHeading = headingOf(headingField[0]);
    step = newStep;
    position.x = (uint16_t)x;
    position.y = (uint16_t)y;
    if (newHeading >= 0) heading = (Heading)newHeading;
    located = true;
    carried = false;
    route = 0;
    dropMoves();
    keep();
  } else if (strcmp_P(kind, PSTR("PAUSE")) == 0 || strcmp_P(kind, PSTR("RESUME")) == 0 ||
             strcmp_P(kind, PSTR("STOP")) == 0) {
    command(kind);
  } else {
    return; /* not a host line this sketch knows */
  }
  lastControl = hseq;
  sayAck(hseq);
}

/* A line from the host (serviceSerial() in serial_lines.h hands it over): a checked line, or a
   command typed by hand. */
static void lineFromHost(char *line, uint8_t length, bool tooLong) {
  if (tooLong || length == 0) return;
  if (line[0] != '$') {
    command(trimSpaces(line)); /* PAUSE, RESUME, STOP typed by hand */
    return;
  }
  if (length < 4 || line[length - 3] != '*') return;
  int8_t high = hexValue(line[length - 2]), low = hexValue(line[length - 1]);
  if (high < 0 || low < 0) return;
  line[length - 3] = '\0';
  char *body = line + 1;
  if (strchr(body, '$') || strchr(body, '*')) return;
  if (crc8((const uint8_t *)body, length - 4) != (uint8_t)(high << 4 | low)) return;
  hostLine(body);
}

/* ---- Driving ---- */

static void driveNextMove() {
  Heading wanted = (Heading)moves[movesHead];
  Cell target = position;
  if (wanted == NORTH) target.y++;
  if (wanted == SOUTH) target.y--;
  if (wanted == EAST) target.x++;
  if (wanted == WEST) target.x--;
  if (wanted != heading) {
    turnTo(wanted);
    heading = wanted;
  }
  if (bumpPressed() || !driveOneCell()) {
    blocked = true;
    obstacle = target;
    movesCount = 0;
    keep();
    sayCell(F("OBS"), target);
    lastHeartbeat = millis();
    return;
  }
  position = target;
  step++;
  movesHead = (movesHead + 1) % CCPP_CAPACITY;
  movesCount--;
  keep();
  sayCell(F("POS"), position);
}

static void sayDone() {
  beginLine(F("DONE"));
  add(step);
  send();
}

static void heartbeat() {
  if (millis() - lastHeartbeat < CCPP_HEARTBEAT_MS) return;
  lastHeartbeat = millis();
  if (!located || carried) {
    sayHere();
  } else if (blocked) {
    sayCell(F("OBS"), obstacle);
  } else if (doneSaid) {
    sayDone();
  } else {
    beginLine(F("WAIT"));
    add(route);
    add(step);
    send();
  }
}

/* ---- Arduino entry points ---- */

void setup() {
  Serial.begin(CCPP_BAUD);
  setupHardware();
  if (kept.magic == KEPT_MAGIC && kept.check == keptCheck() && kept.heading < 4) {
    located = true;
    step = kept.step;
    position = kept.cell;
    heading = (Heading)kept.heading;
  }
  beginLine(F("READY"));
  add(PROTOCOL_VERSION);
  add(CCPP_CAPACITY);
  send();
  sayHere();
  lastHeartbeat = millis();
}

void loop() {
  serviceSerial();
  if (finished) return;
  if (stopRequested) {
    say(F("STOPPED"));
    finish();
    return;
  }
  if (pauseRequested && !paused) {
    paused = true;
    say(F("PAUSED"));
  }
  if (paused) return;
  Cell carriedTo;
  if (located && movedByHand(carriedTo)) {
    position = carriedTo;
    carried = true;
    dropMoves();
    keep();
    sayHere();
    lastHeartbeat = millis();
    return;
  }
  if (located && !blocked && movesCount > 0) {
    driveNextMove();
  } else if (located && !blocked && routeEnds && !doneSaid) {
    doneSaid = true;
    sayDone();
    lastHeartbeat = millis();
  } else {
    heartbeat();
  }
}
