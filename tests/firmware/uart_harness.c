/*
 * uart_harness: run an ATmega2560 firmware image in simavr with UART0 wired to stdin/stdout.
 *
 *   uart_harness FIRMWARE.elf [--press PIN MS]
 *
 * simavr's own command-line runner only logs what the firmware sends and has no way to send it
 * anything.  This runs the same emulator (libsimavr) but passes UART0's bytes through to
 * standard output unchanged, and feeds the bytes that arrive on standard input into UART0's
 * receiver, so a test can talk to the firmware as the host talks to a robot over USB.
 *
 * --press PIN MS pulls port pin PIN (such as E4, the Mega's digital pin 2) to ground MS
 * milliseconds of emulated time after reset and holds it there, as a closed switch would.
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

static void uart_output(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  (void)param;
  putchar((int)value);
  if (value == '\n') fflush(stdout);
}

static avr_cycle_count_t press_pin(struct avr_t *avr, avr_cycle_count_t when, void *param) {
  (void)avr;
  (void)when;
  avr_raise_irq((avr_irq_t *)param, 0);
  return 0; /* once */
}

int main(int argc, char **argv) {
  char press_port = 0;
  int press_bit = 0;
  unsigned long press_ms = 0;
  if (argc == 5 && strcmp(argv[2], "--press") == 0 && strlen(argv[3]) == 2 &&
      argv[3][0] >= 'A' && argv[3][0] <= 'L' && argv[3][1] >= '0' && argv[3][1] <= '7') {
    press_port = argv[3][0];
    press_bit = argv[3][1] - '0';
    press_ms = strtoul(argv[4], NULL, 10);
  } else if (argc != 2) {
    fprintf(stderr, "usage: %s FIRMWARE.elf [--press PIN MS]   (PIN: port letter and bit, E4)\n",
            argv[0]);
    return 2;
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

  /* The bytes go to stdout as they are, not through simavr's coloured log. */
  uint32_t flags = 0;
  avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~AVR_UART_FLAG_STDIO;
  avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                          uart_output, NULL);
  avr_irq_t *uart_input = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON),
                          uart_xon, NULL);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF),
                          uart_xoff, NULL);

  if (press_port) {
    avr_irq_t *pin = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(press_port), press_bit);
    if (!pin) {
      fprintf(stderr, "%s: no pin %c%d on this chip\n", argv[0], press_port, press_bit);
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
