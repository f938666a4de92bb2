/* print.c - see print.h. Every number is formatted into a small buffer on
 * the stack and written with one semihosting call. */
#include "print.h"

#include "semihost.h"

void print_str(const char *s)
{
    semi_write0(s);
}

/* Decimal digits of v into the end of buf (at least 11 chars); returns the first. */
static char *digits(char *end, uint32_t v)
{
    char *p = end;
    *p = '\0';
    do {
        *--p = (char)('0' + (v % 10u));
        v /= 10u;
    } while (v != 0u);
    return p;
}

void print_u32(uint32_t v)
{
    char buf[12];
    semi_write0(digits(&buf[11], v));
}

void print_i32(int32_t v)
{
    char buf[13];
    char *p = digits(&buf[12], (v < 0) ? (0u - (uint32_t)v) : (uint32_t)v);
    if (v < 0) {
        *--p = '-';
    }
    semi_write0(p);
}

void print_tenths(uint32_t v)
{
    char buf[14];
    char *p;
    buf[12] = (char)('0' + (v % 10u));
    buf[13] = '\0';
    p = digits(&buf[11], v / 10u);
    buf[11] = '.';
    semi_write0(p);
}

void print_real(double x)
{
    char buf[20];
    char *p;
    uint32_t m;
    uint32_t i;
    int e = 0;
    int n = 0;
    if (x != x) {
        semi_write0("nan");
        return;
    }
    if (x == 0.0) {
        semi_write0("0");
        return;
    }
    if (x < 0.0) {
        buf[n++] = '-';
        x = -x;
    }
    if (x > 1.7976931348623157e308) {
        buf[n++] = 'i';
        buf[n++] = 'n';
        buf[n++] = 'f';
        buf[n] = '\0';
        semi_write0(buf);
        return;
    }
    /* Bring x into [1, 10): bounded by the double exponent range. */
    for (i = 0u; (i < 330u) && (x >= 10.0); ++i) {
        x /= 10.0;
        ++e;
    }
    for (i = 0u; (i < 330u) && (x < 1.0); ++i) {
        x *= 10.0;
        --e;
    }
    m = (uint32_t)((x * 1e8) + 0.5);
    if (m >= 1000000000u) {
        m /= 10u;
        ++e;
    }
    {
        char d[12];
        const char *q = digits(&d[11], m);
        buf[n++] = *q++;
        buf[n++] = '.';
        while (*q != '\0') {
            buf[n++] = *q++;
        }
    }
    buf[n++] = 'e';
    buf[n++] = (e < 0) ? '-' : '+';
    e = (e < 0) ? -e : e;
    p = digits(&buf[n + 3], (uint32_t)e); /* up to 3 exponent digits */
    while (*p != '\0') {
        buf[n++] = *p++;
    }
    buf[n] = '\0';
    semi_write0(buf);
}
