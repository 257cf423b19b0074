/* vbi-mpi: the scan, study and sobol commands of vbi with their jobs spread
 * over MPI ranks (mpirun -np N vbi-mpi study CONFIG --out DIR). The command
 * line is vbi's, parsed by the same code (src/cli/); each command runs as in
 * vbi on every rank, with the MPI scheduler (scheduler.c) in place of
 * OpenMP; rank 0 alone writes files and prints. */
#include <stdio.h>
#include <string.h>

#include <mpi.h>

#include "cli/cli.h"
#include "cli/memory.h"
#include "mpi/mpi_scheduler.h"

/* As in vbi: parallel over jobs, so BLAS single-threaded. */

static void usage(FILE *f)
{
    fprintf(f, "vbi-mpi %s: vbi scan, study and sobol over MPI ranks\n\n"
               "usage:\n"
               "  mpirun [-np N] vbi-mpi scan CONFIG ...   (the options of vbi scan)\n"
               "  mpirun [-np N] vbi-mpi study CONFIG ...  (the options of vbi study)\n"
               "  mpirun [-np N] vbi-mpi sobol CONFIG ...  (the options of vbi sobol)\n"
               "  vbi-mpi --version | --help\n\n"
               "The files under --out are byte for byte those of vbi ... --threads 1 for\n"
               "any number of ranks; --threads N is the threads of each rank. See vbi help\n"
               "CMD for the options.\n",
               vbi_version());
}

static int run_command(vbi_mpi *m, int argc, char **argv)
{
    if (argc < 2) {
        if (m->rank == 0)
            usage(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--version")) {
        printf("vbi-mpi %s\n", vbi_version());
        return cli_finish_stdout(0);
    }
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        usage(stdout);
        return cli_finish_stdout(0);
    }
    if (strcmp(cmd, "scan") && strcmp(cmd, "study") && strcmp(cmd, "sobol"))
        return cli_usage_error("vbi-mpi runs scan, study and sobol; \"%s\" is not one of them "
                               "(run it with vbi)",
                               cmd);
    cli_opts o;
    int (*run)(const cli_opts *);
    const int rc = cli_parse(argc, argv, &o, &run);
    if (rc >= 0)
        return rc;
    o.scheduler = vbi_mpi_scheduler(m);
    m->stop_flag = cli_interrupt_flag();
    o.follower = m->rank != 0;
    if (o.follower)
        o.plot = 0; /* rank 0 draws the figures (--plot) */
    return cli_finish_stdout(run(&o));
}

int main(int argc, char **argv)
{
    cli_keep_freed_memory();  /* cli/memory.h */
    vbi_blas_single_thread(); /* before any thread starts */
    int provided = MPI_THREAD_SINGLE;
    if (MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
        fprintf(stderr, "vbi-mpi: error: MPI_Init_thread failed\n");
        return 1;
    }
    vbi_mpi m;
    vbi_mpi_init(&m, MPI_COMM_WORLD, provided);
    /* rank 0 speaks for all: the others print nothing (their stdout goes
     * nowhere, their errors reach rank 0 through vbi_mpi_leave) */
    if (m.rank != 0) {
        cli_set_quiet(1);
        if (!freopen("/dev/null", "w", stdout))
            fclose(stdout);
    }
    int rc = run_command(&m, argc, argv);
    vbi_error report;
    rc = vbi_mpi_leave(&m, rc, rc ? cli_last_error() : NULL, &report);
    if (m.rank == 0 && report.code)
        cli_error(&report);
    MPI_Finalize();
    return rc;
}
