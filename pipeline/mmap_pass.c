/* The floor frame_benchmark measures a run against: a fresh process, as small as a process can
 * be, that maps a file read-only and reads every 4-byte word of it once (every point's
 * coordinates among them), as any reader that touches every point must.
 *   mmap_pass FILE */
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

int main(int argc, char** argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: mmap_pass FILE\n");
    return 2;
  }
  const int fd = open(argv[1], O_RDONLY);
  struct stat st;
  if (fd < 0 || fstat(fd, &st) != 0 || st.st_size <= 0) return 1;
  const size_t size = (size_t)st.st_size;
  const uint32_t* w = mmap(NULL, size, PROT_READ, MAP_PRIVATE, fd, 0);
  if (w == MAP_FAILED) return 1;
  uint32_t sum = 0;
  for (size_t i = 0; i < size / 4; ++i) sum += w[i];
  /* The sum decides the exit status, so that the pass is not optimized away. */
  return sum == 0x5eedf00du ? 3 : 0;
}
