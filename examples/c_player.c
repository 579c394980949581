/* c_player: decodes a .bba (or .fba) stream from standard input, read in small chunks,
 * with the bonestream C API, and prints one line per decoded frame:
 *   BBA:  <frame> <K|I|C> b0 <the first bone's 16 values>   (K key, I interpolated, C concealed)
 *   FBA:  <frame> <I|P> <first BAP set>=<value>
 * Usage: c_player [CHUNK_BYTES] < stream      (default 64 bytes per read)
 * Build: cc c_player.c $(pkg-config --cflags --libs bonestream)  or examples/CMakeLists.txt */
#include <stdio.h>
#include <stdlib.h>

#include <bonestream/bonestream.h>

static bs_demuxer* dmx;
static bs_bba_decoder* bba;
static bs_bba_frame* frame;
static bs_fba_decoder* fba;

static void print_bba(void) {
  const double* v = bs_bba_frame_bone(frame, 0);
  uint32_t fl = bs_bba_frame_flags(frame);
  int i;
  printf("%u %c b0", (unsigned)bs_bba_frame_number(frame),
         (fl & BS_FRAME_CONCEALED) ? 'C' : (fl & BS_FRAME_INTERPOLATED) ? 'I' : 'K');
  for (i = 0; v && i < BS_BBA_BONE_COMPONENTS; ++i) printf(" %.17g", v[i]);
  printf("\n");
}

static void print_fba(const bs_fba_frame* f) {
  int b = 0;
  while (b < BS_FBA_NUM_BAPS && !f->mask[b]) ++b;
  printf("%d %c", (int)f->number, (f->flags & BS_FRAME_INTRA) ? 'I' : 'P');
  if (b < BS_FBA_NUM_BAPS) printf(" %d=%d", b + 1, (int)f->value[b]);
  printf("\n");
}

/* Hands over one chunk (NULL: the end of the input) and prints the frames it completes. */
static bs_status feed(const unsigned char* data, size_t n) {
  bs_status s = BS_OK;
  bs_event ev;
  bs_fba_frame f;
  if (fba) {
    s = data ? bs_fba_decoder_send(fba, data, n) : bs_fba_decoder_flush(fba);
    while (s == BS_OK && (s = bs_fba_decoder_receive(fba, &f)) == BS_OK) print_fba(&f);
    return s == BS_AGAIN ? BS_OK : s;
  }
  s = data ? bs_demuxer_push(dmx, data, n) : bs_demuxer_push_end(dmx);
  while (s == BS_OK && (s = bs_demuxer_next(dmx, &ev)) == BS_OK) {
    if (ev.type == BS_EVENT_HEADER && !bba) s = bs_bba_decoder_create(dmx, NULL, &bba);
    if (ev.type == BS_EVENT_DAMAGE) fprintf(stderr, "c_player: %s\n", ev.message);
    if (ev.type == BS_EVENT_UNITS_LOST && bba) bs_bba_decoder_send_lost(bba);
    if (ev.type == BS_EVENT_UNIT && bba && bs_bba_decoder_send_unit(bba, &ev) < 0)
      fprintf(stderr, "c_player: frame %u: %s\n", (unsigned)ev.frame_number, bs_bba_decoder_last_error(bba));
    while (s == BS_OK && bba && bs_bba_decoder_receive(bba, frame) == BS_OK) print_bba();
  }
  if (s == BS_END && bba && bs_bba_decoder_flush(bba) == BS_OK)
    while (bs_bba_decoder_receive(bba, frame) == BS_OK) print_bba();
  return s < 0 ? s : BS_OK;
}

int main(int argc, char** argv) {
  size_t chunk = argc > 1 ? (size_t)strtoul(argv[1], NULL, 10) : 64, n;
  unsigned char buf[4096];
  bs_status s = BS_OK;
  if (chunk < 1 || chunk > sizeof buf) return fprintf(stderr, "c_player: CHUNK_BYTES is 1..4096\n"), 2;
  n = fread(buf, 1, 1, stdin);  /* the first byte tells the format: 0x00 FBA start code */
  if (n == 1 && buf[0] == 0x00) s = bs_fba_decoder_create(NULL, &fba);
  else if ((s = bs_demuxer_create(0, &dmx)) == BS_OK) s = bs_bba_frame_create(&frame);
  if (s == BS_OK && n == 1) s = feed(buf, 1);
  while (s == BS_OK && (n = fread(buf, 1, chunk, stdin)) > 0) s = feed(buf, n);
  if (s == BS_OK) s = feed(NULL, 0);
  if (s < 0)
    fprintf(stderr, "c_player: %s: %s\n", bs_status_name(s),
            fba ? bs_fba_decoder_last_error(fba) : bba ? bs_bba_decoder_last_error(bba) : bs_demuxer_last_error(dmx));
  if (!bba && !fba && s == BS_OK) fprintf(stderr, "c_player: no stream header\n"), s = BS_ERR_TRUNCATED;
  bs_fba_decoder_destroy(fba);
  bs_bba_decoder_destroy(bba);
  bs_bba_frame_destroy(frame);
  bs_demuxer_destroy(dmx);
  return s < 0 ? 1 : 0;
}
