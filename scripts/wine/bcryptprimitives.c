/* Test-only stand-in for Windows 10's bcryptprimitives.dll under wine 8, which lacks it.
 * Rust's std on Windows imports ProcessPrng from it (for HashMap seeds); this forwards to
 * RtlGenRandom (advapi32's SystemFunction036), which wine provides. Built by scripts/setup.sh
 * with mingw into the private wine prefix of scripts/wine-run.sh; never shipped in an FMU. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG n = length > 0x40000000 ? 0x40000000 : (ULONG)length;
        if (!SystemFunction036(data, n)) {
            return FALSE;
        }
        data += n;
        length -= n;
    }
    return TRUE;
}
