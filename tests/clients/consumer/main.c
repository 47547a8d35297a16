#include <stdio.h>
#include <fovea/fovea.h>
#include <fovea/fovea_pacing.h> /* installed, and plain C */
int main(void) {
    fovea_client *c;
    int r = fovea_open(&c, "/nonexistent-fovea-runtime");
    printf("abi %d open %s\n", fovea_abi_version(), fovea_result_name(r));
    fovea_pacing p = {0};
    fovea_pacing_saw(&p, 0, 0);
    fovea_pacing_saw(&p, 1, 1000000);
    return fovea_abi_version() == FOVEA_ABI_VERSION && r == FOVEA_ERR_NO_DAEMON && p.period_ns == 1000000 ? 0 : 1;
}
