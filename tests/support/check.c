#include "check.h"

int check_failures;
int check_total_fail;
int check_total_pass;

void check_run(const char *name, check_fn fn)
{
    check_failures = 0;
    fn();
    if (check_failures == 0) {
        check_total_pass++;
        printf("ok   %s\n", name);
    } else {
        check_total_fail++;
        printf("FAIL %s (%d checks failed)\n", name, check_failures);
    }
}

int check_summary(const char *suite)
{
    printf("%s: %d passed, %d failed\n", suite, check_total_pass, check_total_fail);
    return check_total_fail == 0 ? 0 : 1;
}
