* A 0-1 knapsack: maximise 8a + 11b + 6c + 4d subject to 5a + 7b + 4c + 3d <= 14.
* Worked by hand (examples/README.md): the LP relaxation takes a = b = 1, c = 1/2 (value
* 22), so branch and bound must branch; the integer optimum is b = c = d = 1, a = 0,
* weight 14, value 21.
NAME          KNAPSACK
OBJSENSE
    MAX
ROWS
 N  value
 L  weight
COLUMNS
    MARKER    'MARKER'  'INTORG'
    a         value     8.0        weight    5.0
    b         value     11.0       weight    7.0
    c         value     6.0        weight    4.0
    d         value     4.0        weight    3.0
    MARKER    'MARKER'  'INTEND'
RHS
    rhs       weight    14.0
BOUNDS
 BV bnd       a
 BV bnd       b
 BV bnd       c
 BV bnd       d
ENDATA
