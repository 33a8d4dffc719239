/*
 * serial_lines.h: reading the host's lines over USB serial, which both ccpp-tui sketches
 * (ccpp_follower.ino and ccpp_stream.ino) do.  `ccpp-tui firmware` writes it into the sketch
 * folder beside the sketch; like the sketch it is yours to edit, and an edited copy is kept.
 *
 * The sketch defines CCPP_LINE_CHARS, the longest line it takes, before it includes this, and
 * defines lineFromHost(), which acts on one line.  serviceSerial() reads what the host has sent
 * and hands each whole line to lineFromHost(): the sketch calls it from loop(), and
 * waitWatchingBumper() in motor_hooks.h calls it while the motor hooks wait.
 */
#ifndef CCPP_SERIAL_LINES_H
#define CCPP_SERIAL_LINES_H

#include <Arduino.h>

#ifndef CCPP_LINE_CHARS
#error "define CCPP_LINE_CHARS, the longest line the sketch takes, before including serial_lines.h"
#endif
#if CCPP_LINE_CHARS < 1 || CCPP_LINE_CHARS > 254
#error "CCPP_LINE_CHARS must be from 1 to 254 characters"
#endif

/* The sketch's: act on one line from the host.  `line` holds its `length` characters, ended by
   '\0' (the \r or \n that ended it is not in it).  tooLong: the line had more than
   CCPP_LINE_CHARS characters, and `line` holds only the first of them. */
static void lineFromHost(char *line, uint8_t length, bool tooLong);

static char serialLine[CCPP_LINE_CHARS + 1];
static uint8_t serialLineLength = 0;
static bool serialLineTooLong = false;

/* Read what the host has sent, and hand each line (ended by \n or \r) to lineFromHost(). */
static void serviceSerial() {
  while (Serial.available() > 0) {
    char c = (char)Serial.read();
    if (c == '\n' || c == '\r') {
      serialLine[serialLineLength] = '\0';
      lineFromHost(serialLine, serialLineLength, serialLineTooLong);
      serialLineLength = 0;
      serialLineTooLong = false;
    } else if (serialLineLength < CCPP_LINE_CHARS) {
      serialLine[serialLineLength++] = c;
    } else {
      serialLineTooLong = true;
    }
  }
}

/* `text` without the spaces around it (those after it are cut off in place): a command typed in a
   serial monitor. */
static char *trimSpaces(char *text) {
  while (*text == ' ') text++;
  for (char *end = text + strlen(text); end > text && end[-1] == ' ';) *--end = '\0';
  return text;
}

#endif /* CCPP_SERIAL_LINES_H */
