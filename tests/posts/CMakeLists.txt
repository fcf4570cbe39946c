cp_add_test(NAME test_posts_mechanics SOURCES test_posts_mechanics.c LABELS validation TIMEOUT 300)
cp_add_test(NAME test_posts_momentum SOURCES test_posts_momentum.c LABELS validation TIMEOUT 300)
cp_add_test(NAME test_posts_stiffness SOURCES test_posts_stiffness.c LABELS validation TIMEOUT 120)
cp_add_test(NAME test_posts_drag SOURCES test_posts_drag.c LABELS validation TIMEOUT 300)
