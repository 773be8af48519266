NAME          FEATURES
OBJSENSE
    MIN
ROWS
 N  COST
 E  LIM1
 L  LIM2
 G  LIM3
 N  FREE
COLUMNS
    MARKER                 'MARKER'                 'INTORG'
    X1        COST         1.0   LIM1         1.0
    X1        LIM2         1.0
    MARKER                 'MARKER'                 'INTEND'
    X2        COST         2.0   LIM2         1.0
    X2        LIM3         1.0   FREE         3.0
    X3        COST        -1.0   LIM1         1.0
RHS
    RHS       COST         1.5   LIM1         4.0
    RHS       LIM2         5.0   LIM3         1.0
RANGES
    RNG       LIM1         2.0   LIM2        -3.0
    RNG       LIM3         1.0
BOUNDS
 UP BND       X1           4.0
 LO BND       X2          -1.0
 UP BND       X2           1e30
 MI BND       X3
 UP BND       X3           3.0
ENDATA
