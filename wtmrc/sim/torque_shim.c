/*
 * torque_shim.c: a grid that removes the generator torque, as a Bladed-style DISCON library around another.
 *
 *   void DISCON(float *avrSWAP, int *aviFAIL, const char *accINFILE, char *avcOUTNAME, char *avcMSG)
 *
 * OpenFAST's ServoDyn applies the torque a DISCON library demands (record 47) as the generator torque and
 * reports the applied torque back in record 23 at the next call. This library stands between ServoDyn and
 * the controller (the "inner" library): it passes every call through unchanged, the inner library getting
 * its own parameter file as accINFILE (record 50 set to that name's length with the NUL for the call, and
 * restored after it), and then overwrites the demanded generator torque by 0 for start <= t < end, t being
 * record 2 (the time as ServoDyn sends it, float32). The controller is not told: it sees the loss in the
 * measured torque, as on a real grid. Its pitch demand and everything else it writes pass unchanged.
 *
 * Its own parameter file (accINFILE) has four keyed lines, '#' starting a comment:
 *
 *   wtmrc-torque-shim 1
 *   library PATH           the inner DISCON library (relative to this file's folder, or absolute)
 *   infile PATH            the inner library's parameter file (the same)
 *   remove_torque START END  the interval, s: 0 <= START < END
 *
 * STATUS 0 reads the file and loads the inner library (dlopen, RTLD_NOW | RTLD_LOCAL: a library loaded
 * under another path is another instance); STATUS -1 passes the call through and unloads it. A file that
 * does not read, or an inner library that does not load, is aviFAIL = -1 with one line in avcMSG.
 * Standard C99, libdl and nothing else; the record numbers come from the generated header wtmrc_discon.h
 * (wtmrc.control.avrswap.RECORDS), as the exported MRC library's do.
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wtmrc_discon.h"

#define REC(n) avrSWAP[(n) - 1]
#define PATH_SIZE 4096

typedef void (*discon_fn)(float *, int *, const char *, char *, char *);

static void *inner_handle = NULL;
static discon_fn inner = NULL;
static char inner_infile[PATH_SIZE];
static double t_start, t_end;

static int fail(char *msg, size_t size, const char *path, const char *what, const char *detail)
{
    snprintf(msg, size, "wtmrc_torque_shim: parameter file %.300s: %.300s%.600s", path, what, detail);
    return -1;
}

/* path, relative to the folder of base unless absolute, into out */
static int resolve(const char *base, const char *path, char *out)
{
    const char *slash = strrchr(base, '/');
    size_t dir = (path[0] == '/' || slash == NULL) ? 0 : (size_t)(slash - base) + 1;
    size_t here = (path[0] != '/' && dir == 0) ? 2 : 0;   /* "./": dlopen searches a name without '/' */
    if (here + dir + strlen(path) + 1 > PATH_SIZE) return -1;
    memcpy(out, "./", here);
    memcpy(out + here, base, dir);
    strcpy(out + here + dir, path);
    return 0;
}

/* the value of a line "KEY VALUE": the rest of the line after the key, blanks trimmed */
static char *value_of(char *line, const char *key)
{
    size_t n = strlen(key), end;
    char *v;
    if (strncmp(line, key, n) != 0 || (line[n] != ' ' && line[n] != '\t')) return NULL;
    v = line + n;
    while (*v == ' ' || *v == '\t') v++;
    end = strlen(v);
    while (end > 0 && (v[end - 1] == ' ' || v[end - 1] == '\t' || v[end - 1] == '\r')) v[--end] = '\0';
    return *v ? v : NULL;
}

static int read_file(const char *path, char *library, char *msg, size_t size)
{
    static const char *keys[] = {"wtmrc-torque-shim", "library", "infile", "remove_torque"};
    char line[PATH_SIZE + 64], detail[PATH_SIZE + 64], *v, *end, *hash;
    int k = 0;
    FILE *fh = fopen(path, "r");
    if (fh == NULL) return fail(msg, size, path, "cannot be opened", "");
    while (fgets(line, sizeof line, fh) != NULL) {
        if ((hash = strchr(line, '#')) != NULL) *hash = '\0';
        line[strcspn(line, "\n")] = '\0';
        v = line + strspn(line, " \t\r");
        if (*v == '\0') continue;
        if (k == 4) { fclose(fh); return fail(msg, size, path, "has a line after remove_torque: ", v); }
        if ((v = value_of(v, keys[k])) == NULL) {
            fclose(fh);
            snprintf(detail, sizeof detail, "line '%s VALUE' expected, found '%.200s'", keys[k], line);
            return fail(msg, size, path, detail, "");
        }
        if (k == 0 && strcmp(v, "1") != 0) { fclose(fh); return fail(msg, size, path, "is not version 1: ", v); }
        if ((k == 1 || k == 2) && resolve(path, v, k == 1 ? library : inner_infile) != 0) {
            fclose(fh);
            return fail(msg, size, path, "names a path that is too long: ", v);
        }
        if (k == 3) {
            t_start = strtod(v, &end);
            t_end = strtod(end, &end);
            while (*end == ' ' || *end == '\t') end++;
            if (*end != '\0' || !isfinite(t_start) || !isfinite(t_end) || !(t_start >= 0.0 && t_end > t_start)) {
                fclose(fh);
                return fail(msg, size, path, "remove_torque must be two numbers START END (s), 0 <= START < END; got ", v);
            }
        }
        k++;
    }
    fclose(fh);
    if (k < 4) return fail(msg, size, path, "ends early: missing the line ", keys[k]);
    return 0;
}

static int first_call(const float *avrSWAP, const char *accINFILE, char *msg, size_t size)
{
    char path[PATH_SIZE], library[PATH_SIZE];
    size_t n = 0, limit = sizeof path - 1;
    int given = (int)REC(WTMRC_R_INFILE_LENGTH);
    if (given > 0 && (size_t)given < limit) limit = (size_t)given;
    while (n < limit && accINFILE[n] != '\0') { path[n] = accINFILE[n]; n++; }
    while (n > 0 && path[n - 1] == ' ') n--;   /* a Fortran caller pads with blanks */
    path[n] = '\0';
    if (inner_handle != NULL) { dlclose(inner_handle); inner_handle = NULL; inner = NULL; }
    if (read_file(path, library, msg, size) != 0) return -1;
    inner_handle = dlopen(library, RTLD_NOW | RTLD_LOCAL);
    if (inner_handle == NULL) return fail(msg, size, path, "its library does not load: ", dlerror());
    *(void **)(&inner) = dlsym(inner_handle, "DISCON");
    if (inner == NULL) {
        dlclose(inner_handle);
        inner_handle = NULL;
        return fail(msg, size, path, "its library has no DISCON symbol: ", library);
    }
    return 0;
}

void DISCON(float *avrSWAP, int *aviFAIL, const char *accINFILE, char *avcOUTNAME, char *avcMSG)
{
    char msg[1024];
    int status = (int)REC(WTMRC_R_STATUS), size = (int)REC(WTMRC_R_MESSAGE_LENGTH);
    size_t msg_size = (size > 0 && size < (int)sizeof msg) ? (size_t)size : sizeof msg;
    float own_length;
    double t;
    if (status == 0 && first_call(avrSWAP, accINFILE, msg, msg_size) != 0) {
        *aviFAIL = -1;
        memcpy(avcMSG, msg, strlen(msg) + 1);
        return;
    }
    if (inner == NULL) {
        if (status < 0) { *aviFAIL = 0; avcMSG[0] = '\0'; return; }
        snprintf(msg, msg_size, "wtmrc_torque_shim: called with STATUS %d before the first call (STATUS 0)", status);
        *aviFAIL = -1;
        memcpy(avcMSG, msg, strlen(msg) + 1);
        return;
    }
    own_length = REC(WTMRC_R_INFILE_LENGTH);
    REC(WTMRC_R_INFILE_LENGTH) = (float)(strlen(inner_infile) + 1);
    inner(avrSWAP, aviFAIL, inner_infile, avcOUTNAME, avcMSG);
    REC(WTMRC_R_INFILE_LENGTH) = own_length;
    t = (double)REC(WTMRC_R_TIME);
    if (status >= 0 && *aviFAIL >= 0 && t_start <= t && t < t_end) REC(WTMRC_R_DEMANDED_GENERATOR_TORQUE) = 0.0f;
    if (status < 0 || *aviFAIL < 0) {
        dlclose(inner_handle);
        inner_handle = NULL;
        inner = NULL;
    }
}
