/*
 * uart_harness: run an ATmega2560 firmware image in simavr with UART0 wired to stdin/stdout.
 *
 *   uart_harness FIRMWARE.elf [--press PIN MS | --control]
 *
 * simavr's own command-line runner only logs what the firmware sends and has no way to send it
 * anything.  This runs the same emulator (libsimavr) but passes UART0's bytes through to
 * standard output unchanged, and feeds the bytes that arrive on standard input into UART0's
 * receiver, so a test can talk to the firmware as the host talks to a robot over USB.
 *
 * --press PIN MS pulls port pin PIN (such as E4, the Mega's digital pin 2) to ground MS
 * milliseconds of emulated time after reset and holds it there, as a closed switch would.
 *
 * --control runs in lock step with a test that plays the world around the robot: after every
 * line the firmware sends (its '\n' on the wire) the emulation stops until a line "go" arrives
 * on file descriptor 3.  Before it, "press PIN" pulls a pin to ground, "release PIN" lets it go
 * (the pull-up takes it high) and "reset" resets the AVR as its reset pin would (RAM is kept,
 * the registers and peripherals start over).  Time in the emulation only passes while it runs,
 * so a test sees each line, and can press the bumper, before the firmware takes another step.
 *
 * It exits with status 0 when the firmware halts (sleeps with interrupts off), 1 if it crashes.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_irq.h>
#include <simavr/sim_time.h>

/* How many avr_run() calls between looks at standard input. */
#define INPUT_POLL_INTERVAL 2000

/* simavr raises XON while the receiver is enabled and its FIFO has room, XOFF when it is full. */
static int receiver_ready = 0;

static void uart_xon(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  (void)param;
  if (value) receiver_ready = 1;
}

static void uart_xoff(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  (void)param;
  if (value) receiver_ready = 0;
}

/* Set when the firmware has sent a whole line, in --control mode. */
static int line_sent = 0;

static void uart_output(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  (void)param;
  putchar((int)value);
  if (value == '\n') {
    fflush(stdout);
    line_sent = 1;
  }
}

/* The irq of port pin "E4" and friends, or NULL. */
static avr_irq_t *pin_irq(avr_t *avr, const char *name) {
  if (strlen(name) != 2 || name[0] < 'A' || name[0] > 'L' || name[1] < '0' || name[1] > '7')
    return NULL;
  return avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(name[0]), name[1] - '0');
}

/* The bytes go to stdout as they are, not through simavr's coloured log (again after a reset). */
static void uart_to_stdout(avr_t *avr) {
  uint32_t flags = 0;
  avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~AVR_UART_FLAG_STDIO;
  avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
}

/* The pins --control has set, and the level each was left at. */
#define MAX_PINS 8
static avr_irq_t *set_pins[MAX_PINS];
static int set_levels[MAX_PINS];
static int set_count = 0;

static void set_pin(avr_irq_t *pin, int level) {
  int i = 0;
  while (i < set_count && set_pins[i] != pin) i++;
  if (i == set_count && set_count < MAX_PINS) set_count++;
  set_pins[i] = pin;
  set_levels[i] = level;
  avr_raise_irq(pin, level);
}

/* After a reset, as after power-on, every pin reads as the registers say and the switches
   this harness holds read as they are held.  A reset clears the ports' registers, but simavr
   keeps each pin irq's last value and passes on only changes: a pin that read high before the
   reset would stay low, since the sketch's pull-up (1 written to PORT) raises the irq to the 1
   it already has.  So a bump pin never pressed would read pressed.  Every pin irq is first put
   back to the 0 of the cleared registers, then each pin held here flipped and back to its level. */
static void restore_pins(avr_t *avr) {
  for (char port = 'A'; port <= 'L'; port++) {
    for (int bit = 0; bit < 8; bit++) {
      avr_irq_t *pin = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(port), bit);
      if (pin && pin->value) avr_raise_irq(pin, 0);
    }
  }
  for (int i = 0; i < set_count; i++) {
    avr_raise_irq(set_pins[i], !set_levels[i]);
    avr_raise_irq(set_pins[i], set_levels[i]);
  }
}

/* --control: read commands from fd 3 until "go"; returns 0 when fd 3 is closed. */
static int take_control(avr_t *avr) {
  static char line[64];
  static size_t length = 0;
  for (;;) {
    char c;
    ssize_t got = read(3, &c, 1);
    if (got <= 0) return 0;
    if (c != '\n') {
      if (length < sizeof line - 1) line[length++] = c;
      continue;
    }
    line[length] = '\0';
    length = 0;
    if (strcmp(line, "go") == 0) return 1;
    if (strcmp(line, "reset") == 0) {
      avr_reset(avr);
      uart_to_stdout(avr);
      restore_pins(avr);
      receiver_ready = 0;
    } else if (strncmp(line, "press ", 6) == 0 || strncmp(line, "release ", 8) == 0) {
      int press = line[0] == 'p';
      avr_irq_t *pin = pin_irq(avr, line + (press ? 6 : 8));
      if (!pin) {
        fprintf(stderr, "uart_harness: no pin in '%s'\n", line);
        return 0;
      }
      set_pin(pin, press ? 0 : 1);
    } else {
      fprintf(stderr, "uart_harness: unknown control '%s'\n", line);
      return 0;
    }
  }
}

static avr_cycle_count_t press_pin(struct avr_t *avr, avr_cycle_count_t when, void *param) {
  (void)avr;
  (void)when;
  avr_raise_irq((avr_irq_t *)param, 0);
  return 0; /* once */
}

int main(int argc, char **argv) {
  const char *press_pin_name = NULL;
  unsigned long press_ms = 0;
  int control = 0;
  if (argc == 5 && strcmp(argv[2], "--press") == 0) {
    press_pin_name = argv[3];
    press_ms = strtoul(argv[4], NULL, 10);
  } else if (argc == 3 && strcmp(argv[2], "--control") == 0) {
    control = 1;
  } else if (argc != 2) {
    fprintf(stderr,
            "usage: %s FIRMWARE.elf [--press PIN MS | --control]   (PIN: port letter and bit, E4)\n",
            argv[0]);
    return 2;
  }
  /* With --control, standard output carries the UART alone: simavr's loader says what it
     loaded on standard error instead, so the test's count of lines is the firmware's. */
  int saved_stdout = -1;
  if (control) {
    fflush(stdout);
    saved_stdout = dup(STDOUT_FILENO);
    dup2(STDERR_FILENO, STDOUT_FILENO);
  }
  elf_firmware_t firmware = {{0}};
  if (elf_read_firmware(argv[1], &firmware) != 0) {
    fprintf(stderr, "%s: cannot read %s\n", argv[0], argv[1]);
    return 2;
  }
  avr_t *avr = avr_make_mcu_by_name("atmega2560");
  if (!avr) return 2;
  avr_init(avr);
  firmware.frequency = 16000000;
  avr_load_firmware(avr, &firmware);
  if (control) {
    fflush(stdout);
    dup2(saved_stdout, STDOUT_FILENO);
    close(saved_stdout);
  }

  uart_to_stdout(avr);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                          uart_output, NULL);
  avr_irq_t *uart_input = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON),
                          uart_xon, NULL);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF),
                          uart_xoff, NULL);

  if (press_pin_name) {
    avr_irq_t *pin = pin_irq(avr, press_pin_name);
    if (!pin) {
      fprintf(stderr, "%s: no pin %s on this chip\n", argv[0], press_pin_name);
      return 2;
    }
    avr_cycle_timer_register(avr, avr_usec_to_cycles(avr, press_ms * 1000UL), press_pin, pin);
  }

  fcntl(STDIN_FILENO, F_SETFL, fcntl(STDIN_FILENO, F_GETFL) | O_NONBLOCK);
  int input_open = 1;
  /* Bytes read from stdin, handed to the UART one at a time while it takes them (a byte sent
     before Serial.begin() would be lost, as on the real board). */
  unsigned char pending[256];
  size_t pending_start = 0, pending_end = 0;
  for (unsigned long run = 0;; run++) {
    int state = avr_run(avr);
    if (state == cpu_Done || state == cpu_Crashed) {
      fflush(stdout);
      return state == cpu_Done ? 0 : 1;
    }
    if (control && line_sent) {
      line_sent = 0;
      if (!take_control(avr)) return 0;
    }
    if (run % INPUT_POLL_INTERVAL != 0) continue;
    if (input_open && pending_start == pending_end) {
      ssize_t got = read(STDIN_FILENO, pending, sizeof pending);
      if (got == 0 || (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) input_open = 0;
      pending_start = 0;
      pending_end = got > 0 ? (size_t)got : 0;
    }
    if (receiver_ready && pending_start < pending_end) {
      avr_raise_irq(uart_input, pending[pending_start++]);
    }
  }
}
