cp_add_test(NAME test_posts_mechanics SOURCES test_posts_mechanics.c LABELS validation TIMEOUT 300)
