/* c_player: decodes an .fba stream from standard input, read in small chunks, with the
 * bonestream C API, and prints one line per decoded frame:
 *   FBA:  <frame> <I|P> <first BAP set>=<value>
 * Usage: c_player [CHUNK_BYTES] < stream      (default 64 bytes per read)
 * Build: cc c_player.c $(pkg-config --cflags --libs bonestream)  or examples/CMakeLists.txt */
#include <stdio.h>
#include <stdlib.h>

#include <bonestream/bonestream.h>

static int fail(const char* what, bs_status s, const char* message) {
  fprintf(stderr, "c_player: %s: %s: %s\n", what, bs_status_name(s), message);
  return 1;
}

static void print_fba(const bs_fba_frame* f) {
  int b = 0;
  while (b < BS_FBA_NUM_BAPS && !f->mask[b]) ++b;
  printf("%d %c", (int)f->number, (f->flags & BS_FRAME_INTRA) ? 'I' : 'P');
  if (b < BS_FBA_NUM_BAPS) printf(" %d=%d", b + 1, (int)f->value[b]);
  printf("\n");
}

int main(int argc, char** argv) {
  size_t chunk = argc > 1 ? (size_t)strtoul(argv[1], NULL, 10) : 64;
  unsigned char buf[4096];
  bs_fba_decoder* fba = NULL;
  bs_fba_frame frame;
  bs_status s;
  size_t n;
  int done = 0;
  if (chunk < 1 || chunk > sizeof buf) return fail("chunk size", BS_ERR_INVALID_ARGUMENT, "1..4096");
  if ((s = bs_fba_decoder_create(NULL, &fba)) != BS_OK) return fail("create", s, "");
  while (!done) {
    n = fread(buf, 1, chunk, stdin);
    if (n > 0) {
      s = bs_fba_decoder_send(fba, buf, n);
    } else {
      s = bs_fba_decoder_flush(fba);
      done = 1;
    }
    if (s != BS_OK) break;
    while ((s = bs_fba_decoder_receive(fba, &frame)) == BS_OK) print_fba(&frame);
    if (s < 0 || s == BS_END) break;
  }
  if (s < 0) {
    fail("decode", s, bs_fba_decoder_last_error(fba));
    bs_fba_decoder_destroy(fba);
    return 1;
  }
  bs_fba_decoder_destroy(fba);
  return 0;
}
