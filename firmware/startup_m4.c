/*
 * Start-up code for a Cortex-M4F without any vendor library: the vector table, the
 * reset handler (FPU on, .data copied, .bss zeroed, semihosting opened, main, exit)
 * and a fault handler that reports through semihosting and exits non-zero, so a test
 * under QEMU never hangs in a fault loop.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

extern uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _stack_top[];
extern void initialise_monitor_handles(void);
int main(void);
void Reset_Handler(void);
void Fault_Handler(void);

#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)

__attribute__((section(".isr_vector"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))_stack_top, /* initial stack pointer */
    Reset_Handler,
    Fault_Handler, /* NMI */
    Fault_Handler, /* HardFault */
    Fault_Handler, /* MemManage */
    Fault_Handler, /* BusFault */
    Fault_Handler, /* UsageFault */
};

void Reset_Handler(void)
{
    uint32_t *src = _sidata, *dst;
    /* CP10 and CP11 full access: the FPU, before any floating-point instruction */
    SCB_CPACR |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    for (dst = _sdata; dst < _edata;)
        *dst++ = *src++;
    for (dst = _sbss; dst < _ebss;)
        *dst++ = 0;
    initialise_monitor_handles();
    exit(main());
}

void Fault_Handler(void)
{
    static const char msg[] = "target: fault (HardFault/MemManage/BusFault/UsageFault)\n";
    fwrite(msg, 1, sizeof msg - 1, stderr);
    exit(3);
}
