/* TEST-ONLY stand-in for bcryptprimitives.dll!ProcessPrng, which Rust's std imports on
 * Windows 10+ and Wine 8 lacks. Built with mingw-w64 and placed next to the test importer's
 * .exe only, so that our DLLs load under wine64 in CI. Real Windows has the original; this is
 * never shipped in an FMU. It forwards to RtlGenRandom (advapi32!SystemFunction036). */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
    while (len > 0) {
        ULONG chunk = len > 0x7fffffff ? 0x7fffffff : (ULONG)len;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        len -= chunk;
    }
    return TRUE;
}
