"""Butcher tableaux of Simulink's fixed-step solvers ode1..ode5.

Each is (A, b, c, order). Sources: Hairer, Nørsett & Wanner, Solving ODEs I (Euler,
Heun, RK4); Bogacki & Shampine, Appl. Math. Lett. 2 (1989) 321 (3rd-order weights);
Dormand & Prince, J. Comp. Appl. Math. 6 (1980) 19 (5th-order weights).
"""

from fractions import Fraction as F

EULER = ([[]], [1], [0], 1)

HEUN = ([[], [1]], [F(1, 2), F(1, 2)], [0, 1], 2)

BOGACKI_SHAMPINE = (
    [[], [F(1, 2)], [0, F(3, 4)]],
    [F(2, 9), F(1, 3), F(4, 9)],
    [0, F(1, 2), F(3, 4)],
    3,
)

RK4 = (
    [[], [F(1, 2)], [0, F(1, 2)], [0, 0, 1]],
    [F(1, 6), F(1, 3), F(1, 3), F(1, 6)],
    [0, F(1, 2), F(1, 2), 1],
    4,
)

DORMAND_PRINCE = (
    [[],
     [F(1, 5)],
     [F(3, 40), F(9, 40)],
     [F(44, 45), F(-56, 15), F(32, 9)],
     [F(19372, 6561), F(-25360, 2187), F(64448, 6561), F(-212, 729)],
     [F(9017, 3168), F(-355, 33), F(46732, 5247), F(49, 176), F(-5103, 18656)]],
    [F(35, 384), 0, F(500, 1113), F(125, 192), F(-2187, 6784), F(11, 84)],
    [0, F(1, 5), F(3, 10), F(4, 5), F(8, 9), 1],
    5,
)
