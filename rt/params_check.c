/* params_check: validates parameter files with the reader of fricomp_rt (params_json.c),
 * for tests/test_params_file.py, which compares it with the Python reader; built under
 * ASan + UBSan by `make -C rt params-check`.
 *
 *   params_check [LOAD] FILE...     one line per file: "ok" or "refused<TAB>reason"
 *   params_check [LOAD] -           the same for the file names on standard input, one a line
 *   params_check --write OUT FILE   reads FILE and writes it to OUT with fc_rt_params_write
 *
 * LOAD also loads each file, with the loader of `fricomp_rt --params` (fc_rt_params_load), into
 * the controller that fricomp_rt loads into:
 *   --load, --load-recommended  `--controller neurofuzzy`: fc_controller_recommended_config
 *                               (NNI 4-5-1 without biases, NFN terms 1 1 2, weight limit 2)
 *   --load-default              `--controller neurofuzzy --commission off`: fc_controller_default_config
 *                               of the neuro-fuzzy kind (NFN terms 3 3 2, weight limit 100)
 * (fricomp_rt's other options change no size or limit a parameter file is checked against). */
#include <stdio.h>
#include <string.h>

#include "fc_recommended.h"
#include "params_json.h"

enum { LOAD_NONE = 0, LOAD_RECOMMENDED = 1, LOAD_DEFAULT = 2 };

static int check(const char *path, int load)
{
    static fc_controller_t ctrl; /* one controller, reset per file: set_params must start from the same state */
    fc_nfc_params_t p;
    char err[512];
    int rc;
    if (load) {
        fc_controller_config_t cfg =
            load == LOAD_DEFAULT ? fc_controller_default_config() : fc_controller_recommended_config(1);
        cfg.kind = FC_CONTROLLER_NEUROFUZZY;
        if (fc_controller_init(&ctrl, &cfg) != FC_OK)
            return fprintf(stderr, "params_check: the default controller is refused\n"), -1;
        rc = fc_rt_params_load(path, &ctrl, err, sizeof err);
    } else
        rc = fc_rt_params_read(path, &p, err, sizeof err);
    if (rc == 0)
        puts("ok");
    else
        printf("refused\t%s\n", err);
    return 0;
}

int main(int argc, char **argv)
{
    int i = 1, load = 0;
    char line[4096];
    if (argc == 4 && strcmp(argv[1], "--write") == 0) {
        fc_nfc_params_t p;
        char err[512];
        if (fc_rt_params_read(argv[3], &p, err, sizeof err) != 0 ||
            fc_rt_params_write(argv[2], &p, err, sizeof err) != 0)
            return fprintf(stderr, "params_check: %s\n", err), 1;
        return 0;
    }
    if (i < argc && (strcmp(argv[i], "--load") == 0 || strcmp(argv[i], "--load-recommended") == 0))
        load = LOAD_RECOMMENDED, ++i;
    else if (i < argc && strcmp(argv[i], "--load-default") == 0)
        load = LOAD_DEFAULT, ++i;
    if (i == argc) {
        fprintf(stderr, "usage: params_check [--load | --load-recommended | --load-default] FILE... | -  or  "
                        "params_check --write OUT FILE\n");
        return 2;
    }
    if (strcmp(argv[i], "-") == 0) {
        while (fgets(line, sizeof line, stdin)) {
            line[strcspn(line, "\n")] = 0;
            if (check(line, load))
                return 1;
        }
        return 0;
    }
    for (; i < argc; ++i)
        if (check(argv[i], load))
            return 1;
    return 0;
}
