#include <stdio.h>
#include <fovea/fovea.h>
int main(void) {
    fovea_client *c;
    int r = fovea_open(&c, "/nonexistent-fovea-runtime");
    printf("abi %d open %s\n", fovea_abi_version(), fovea_result_name(r));
    return fovea_abi_version() == FOVEA_ABI_VERSION && r == FOVEA_ERR_NO_DAEMON ? 0 : 1;
}
