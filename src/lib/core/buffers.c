/*
 * buffers.c -- large arrays on transparent huge pages.
 *
 * A 512^2 build touches some 30 MB of arrays at set-up (the ocean's
 * spectra, heights, slopes, the propagator's tables); on 4 KiB pages that
 * is some 6000 page faults, a fifth of a still's whole run on this
 * machine kind (measured: 0.119 s -> 0.096 s with huge pages). Arrays of
 * 2 MiB and more are therefore 2 MiB aligned and their whole huge pages
 * marked MADV_HUGEPAGE,
 * which the kernel honours where transparent huge pages are set to
 * "madvise" (Debian's default) or "always". Huge pages also spare the TLB
 * in the propagator's column pass, which strides through N rows. Smaller
 * arrays are 64-byte aligned, which satisfies every FFTW SIMD codelet, so
 * FFTW plans made on one buffer run on any other.
 * (Small pages are dear here: a first write of a 4 KiB page costs ~12 us
 * under this machine kind's hypervisor, ~3 ms per MiB, against ~0.07 ms
 * per MiB on huge pages; so the set-up's arrays, the height maps read
 * and a section's buffers are allocated here, not with malloc (the depth
 * stack's slots and the sun's tables stay with malloc: from here they
 * doubled the MPI program's resident memory, Open MPI's allocator
 * settings and glibc's heap at odds). Rounding each array up to whole huge
 * pages was faster still, by ~3 ms of a 512^2 slice, but at N = 384 it
 * held 1.5x the memory: not done.)
 */
#include "core/buffers.h"

#include <stdlib.h>
#include <sys/mman.h>

#define HUGE_PAGE ((size_t)2 << 20)

void *ct_alloc_big(size_t bytes)
{
    size_t align = bytes >= HUGE_PAGE ? HUGE_PAGE : 64;
    void *ptr = NULL;
    if (bytes == 0 || posix_memalign(&ptr, align, bytes) != 0) return NULL;
#ifdef MADV_HUGEPAGE
    /* the whole huge pages only: a 512^2 half spectrum is 2 MiB and 100
     * KiB, whose tail on a huge page would be 2 MiB zeroed for 100 KiB */
    if (align == HUGE_PAGE) madvise(ptr, bytes / HUGE_PAGE * HUGE_PAGE, MADV_HUGEPAGE);  /* advice: may fail */
#endif
    return ptr;
}

void ct_free_big(void *ptr) { free(ptr); }
