/*
 * Stack painting on the target, shared by closed_loop.c and controller_only.c: fill the
 * unused stack with a pattern, later find the lowest word that no longer holds it. Only
 * the target has a known stack region (_stack_bottom, from mps2_an386.ld).
 */
#ifndef FC_FIRMWARE_STACK_PAINT_H
#define FC_FIRMWARE_STACK_PAINT_H

#include <stdint.h>

extern uint32_t _stack_bottom[];
#define PAINT 0xC0FFEE5Au

static uintptr_t stack_pointer(void)
{
    uintptr_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    return sp;
}

/* paints from the bottom of the stack up to a margin below the caller's frame and
 * returns that stack pointer, the reference the depth is measured from */
static __attribute__((noinline)) uintptr_t paint_stack(void)
{
    uintptr_t sp = stack_pointer();
    volatile uint32_t *p = _stack_bottom;
    while ((uintptr_t)p < sp - 32)
        *p++ = PAINT;
    return sp;
}

/* bytes of stack used below `ref` since paint_stack returned it */
static uint32_t stack_used(uintptr_t ref)
{
    const volatile uint32_t *p = _stack_bottom;
    while (*p == PAINT)
        ++p;
    return (uint32_t)(ref - (uintptr_t)p);
}

#endif
