/* TEST ONLY: a stand-in for Windows' bcryptprimitives.dll, which Wine 8 lacks.
 *
 * Rust's standard library for Windows (10 and later) imports ProcessPrng from it, so
 * neither our win64 FMUs nor our Windows test programs load under Wine 8 without it.
 * Real Windows 10+ has the DLL; it is never shipped. tests/test_portable.py builds this
 * with mingw-w64 into the system32 of the wine prefix of the cross tests (.tools/wine).
 * It fills the buffer from RtlGenRandom (advapi32's SystemFunction036), which Wine has. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length)
{
    while (length > 0) {
        ULONG chunk = length > 0x7fffffff ? 0x7fffffff : (ULONG)length;
        if (!SystemFunction036(data, chunk))
            return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
